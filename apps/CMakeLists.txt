# The apps' layers, each a library linking only the layers below it (tests/check_layering.py
# checks every include): cli -> measurements -> io -> parallel -> protocols -> analysis, engine.
# Headers are named with their layer from this folder: #include "io/output.hpp".

# protocols: physics on plain structs (building and relaxing scenes, knobbed mixtures, cooling,
# umbrella sampling); no file format, no ranks, no command line.
add_library(grains_protocols STATIC protocols/scene.cpp protocols/prepare_scene.cpp
  protocols/driven_gain.cpp protocols/switching_run.cpp
  protocols/contact_breaking.cpp
  protocols/knobbed_mixture.cpp protocols/melt.cpp protocols/inherent_structure.cpp protocols/cooling_run.cpp protocols/umbrella_sampling.cpp
  protocols/progress_shown.cpp)
target_include_directories(grains_protocols PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(grains_protocols PUBLIC grains_engine grains_analysis
                      tomlplusplus::tomlplusplus PRIVATE grains_warnings)

# parallel: ranks and teams (MPI), dealing units by cost, parallel jobs, progress, timing.
add_library(grains_parallel STATIC parallel/partition.cpp parallel/deal_units.cpp
  parallel/parallel_jobs.cpp parallel/progress.cpp parallel/run_timing.cpp)
target_link_libraries(grains_parallel PUBLIC grains_protocols nlohmann_json::nlohmann_json
                      PRIVATE grains_warnings)
if(GRAINS_MPI)
  set_source_files_properties(parallel/partition.cpp PROPERTIES COMPILE_DEFINITIONS GRAINS_MPI)
  target_link_libraries(grains_parallel PRIVATE MPI::MPI_C)
endif()

# io: scenes from TOML and their schema, configuration files, checkpoints, output folders and
# files. The built-in default scene is scenes/device.toml, compiled in so `grains run` works
# anywhere.
file(READ ${PROJECT_SOURCE_DIR}/scenes/device.toml GRAINS_DEVICE_TOML)
configure_file(io/scene_device.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/io/scene_device.hpp @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/scenes/device.toml)
add_library(grains_io STATIC io/scene_file.cpp io/scene_schema.cpp io/checks.cpp
  io/scene_description.cpp io/configuration_file.cpp io/crystallize_records.cpp
  io/crystallize_checkpoint.cpp io/crystallize_checkpoint_check.cpp io/output.cpp
  io/output_folder.cpp io/folder_manifest.cpp io/data_dir.cpp io/interrupt_notice.cpp io/figure_axes.cpp
  io/part_checkpoint.cpp io/crystallize_interrupt.cpp)
target_include_directories(grains_io PRIVATE ${CMAKE_CURRENT_BINARY_DIR})
target_compile_definitions(grains_io PUBLIC GRAINS_VERSION="${PROJECT_VERSION}")
target_link_libraries(grains_io PUBLIC grains_parallel tomlplusplus::tomlplusplus
                      nlohmann_json::nlohmann_json PRIVATE grains_warnings)

# measurements: the registry every command, sweep and figure shares, one file per measurement.
add_library(grains_measurements STATIC measurements/measurements.cpp
  measurements/measure_spectrum.cpp measurements/measure_vacf.cpp measurements/measure_gain.cpp
  measurements/measure_switch.cpp measurements/measure_band_knobs.cpp
  measurements/measure_crystallize.cpp measurements/sweep.cpp)
target_link_libraries(grains_measurements PUBLIC grains_io PRIVATE grains_warnings)

# Everything below the command line (what the tests and benchmarks link).
add_library(grains_app INTERFACE)
target_link_libraries(grains_app INTERFACE grains_measurements)

# cli: the commands and main.
add_executable(grains cli/main.cpp cli/cmd_info.cpp cli/cmd_run.cpp cli/cmd_measure.cpp
  cli/cmd_sweep.cpp cli/cmd_figure.cpp cli/cmd_convergence.cpp cli/cmd_nkk.cpp
  cli/figure_crystallize.cpp cli/figure_parts.cpp cli/measure_drawings.cpp
  cli/measure_three_port.cpp)
target_link_libraries(grains PRIVATE grains_app CLI11::CLI11 grains_warnings)
set_target_properties(grains PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

# Prints the key reference of docs/scenes.md from the scene schema (test Docs.ScenesMdMatchesSchema).
add_executable(grains-scene-keys cli/scene_keys.cpp)
target_link_libraries(grains-scene-keys PRIVATE grains_app grains_warnings)
set_target_properties(grains-scene-keys PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

# The data grains reads at run time, copied beside the binary at every build (build/share/grains)
# and installed to P/share/grains: apps/io/data_dir.cpp finds either, so no source path is baked in.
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
