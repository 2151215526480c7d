# The built-in default scene is scenes/device.toml, compiled in so `grains run` works anywhere.
file(READ ${PROJECT_SOURCE_DIR}/scenes/device.toml GRAINS_DEVICE_TOML)
configure_file(scene_device.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/scene_device.hpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scenes/device.toml)

add_library(grains_app STATIC scene.cpp scene_schema.cpp output.cpp prepare_scene.cpp
  measure_spectrum.cpp measure_vacf.cpp measure_gain.cpp measure_switch.cpp measurements.cpp
  parallel_jobs.cpp sweep.cpp data_dir.cpp checks.cpp run_timing.cpp measure_band_knobs.cpp
  measure_crystallize.cpp configuration_file.cpp measure_drawings.cpp measure_three_port.cpp
  knobbed_mixture.cpp cooling_run.cpp umbrella_sampling.cpp crystallize_checkpoint.cpp partition.cpp
  deal_units.cpp interrupt_notice.cpp output_folder.cpp crystallize_checkpoint_check.cpp)
target_include_directories(grains_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR})
target_compile_definitions(grains_app PUBLIC GRAINS_VERSION="${PROJECT_VERSION}")
target_link_libraries(grains_app PUBLIC grains_engine grains_analysis tomlplusplus::tomlplusplus
                      nlohmann_json::nlohmann_json PRIVATE grains_warnings)
if(GRAINS_MPI)
  set_source_files_properties(partition.cpp PROPERTIES COMPILE_DEFINITIONS GRAINS_MPI)
  target_link_libraries(grains_app PRIVATE MPI::MPI_C)
endif()

add_executable(grains main.cpp cmd_info.cpp cmd_run.cpp cmd_measure.cpp cmd_sweep.cpp
  cmd_figure.cpp cmd_convergence.cpp cmd_nkk.cpp figure_crystallize.cpp)
target_link_libraries(grains PRIVATE grains_app CLI11::CLI11 grains_warnings)
set_target_properties(grains PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

# Prints the key reference of docs/scenes.md from the scene schema (test Docs.ScenesMdMatchesSchema).
add_executable(grains-scene-keys scene_keys.cpp)
target_link_libraries(grains-scene-keys PRIVATE grains_app grains_warnings)
set_target_properties(grains-scene-keys PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

# The data grains reads at run time, copied beside the binary at every build (build/share/grains)
# and installed to P/share/grains: apps/data_dir.cpp finds either, so no source path is baked in.
add_custom_target(grains_data ALL
  COMMAND ${CMAKE_COMMAND} -E copy_directory ${PROJECT_SOURCE_DIR}/scenes
          ${PROJECT_BINARY_DIR}/share/grains/scenes
  COMMAND ${CMAKE_COMMAND} -E copy ${PROJECT_SOURCE_DIR}/scripts/plot.py
          ${PROJECT_BINARY_DIR}/share/grains/scripts/plot.py
  COMMENT "Copying scenes and the plot script to share/grains")
add_dependencies(grains grains_data)
install(TARGETS grains RUNTIME DESTINATION bin)
install(DIRECTORY ${PROJECT_SOURCE_DIR}/scenes/ DESTINATION share/grains/scenes)
install(PROGRAMS ${PROJECT_SOURCE_DIR}/scripts/plot.py DESTINATION share/grains/scripts)
