add_executable(grains_tests
  test_model.cpp test_lists.cpp test_dynamics.cpp test_integrator.cpp test_extreme.cpp test_scene.cpp
  test_spectrum.cpp test_vacf.cpp test_gain.cpp test_pressure.cpp
  test_error_bars.cpp test_stability_threads.cpp test_cli_end_to_end.cpp test_files.cpp
  test_input.cpp test_fuzz.cpp test_time_step.cpp test_schema.cpp test_voronoi_nkk.cpp test_ensemble_statistics.cpp
  test_knobbed_body.cpp test_random_stream.cpp test_knob_placements.cpp test_rigid_bodies.cpp
  test_barostat.cpp test_piston.cpp test_configuration_file.cpp test_figures_drawings.cpp
  test_events_condition.cpp test_crystallize.cpp test_fixed_network.cpp test_checkpoint_fuzz.cpp
  test_error_names.cpp test_nkk_input.cpp test_pair_laws.cpp test_hertz_engine.cpp
  test_schema_ranges.cpp test_order_parameters.cpp test_protocols.cpp test_thermostats.cpp
  test_sweep.cpp test_switching_times.cpp test_figure_axes.cpp test_interrupts.cpp
  test_npt_ensemble.cpp test_constant_pressure_cooling.cpp)
target_link_libraries(grains_tests PRIVATE grains_app GTest::gtest_main grains_warnings)
# The variant tests instantiate the force loops themselves: built with the engine's hot-loop flags
# (same ISA, same contraction), so that their copies are the engine's code, SIMD pass included.
add_library(grains_kernel_variant_tests OBJECT test_kernel_variants.cpp)
target_link_libraries(grains_kernel_variant_tests PRIVATE grains_engine GTest::gtest grains_warnings
                      grains_fast)
target_sources(grains_tests PRIVATE $<TARGET_OBJECTS:grains_kernel_variant_tests>)
target_compile_definitions(grains_tests PRIVATE GRAINS_BINARY="$<TARGET_FILE:grains>"
                           GRAINS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(grains_tests grains)
if(GRAINS_NATIVE) # the engine has its AVX-512 passes wherever the CPU has AVX-512
  target_compile_definitions(grains_tests PRIVATE GRAINS_TEST_AVX512_ENGINE=1)
endif()
# The dense eigensolver against Eigen's, and its thread independence.
target_sources(grains_tests PRIVATE test_dense_eigensolver.cpp)
# The partial spectrum against its bisection reference, and its thread independence.
target_sources(grains_tests PRIVATE test_partial_spectrum.cpp)
# Dealing units to MPI ranks by their estimated cost.
target_sources(grains_tests PRIVATE test_deal_units.cpp)
include(GoogleTest)
gtest_discover_tests(grains_tests DISCOVERY_TIMEOUT 60)

# Dependencies point one way: apps/cli -> measurements -> io -> parallel -> protocols -> analysis,
# engine -> engine/model.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME Layering.IncludesPointOneWay
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/check_layering.py ${CMAKE_SOURCE_DIR})

# cmake --install gives a grains that runs from any directory without the source tree.
add_test(NAME Install.RunsFromAnywhere
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_install.sh ${CMAKE_BINARY_DIR})

# docs/scenes.md's key reference is generated from the scene schema: fails when it is stale.
add_test(NAME Docs.ScenesMdMatchesSchema
         COMMAND grains-scene-keys --check ${CMAKE_SOURCE_DIR}/docs/scenes.md)

# grains crystallize killed with SIGKILL after its first checkpoint, resumed: the same files.
add_test(NAME Crystallize.ResumeAfterKillIsIdentical
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_crystallize_resume.sh
                 $<TARGET_FILE:grains> ${CMAKE_SOURCE_DIR})

# Under mpirun with 1, 2 and 3 ranks: the plain run's files (ensembles, a sweep, a figure), and a
# rank that dies or a unit that fails mid-run reported, then resumed to the same files.
if(GRAINS_MPI)
  foreach(case cooling umbrella copies sweep figure resume errors)
    add_test(NAME Mpi.${case}
             COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_mpi.sh $<TARGET_FILE:grains>
                     ${MPIEXEC_EXECUTABLE} ${CMAKE_SOURCE_DIR} ${case})
  endforeach()
endif()

# The README's instructions for comparing two output folders work as written.
add_test(NAME Docs.CompareOutputsAsTheReadmeSays
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_compare_outputs.sh $<TARGET_FILE:grains>
                 ${CMAKE_SOURCE_DIR})

# The layering check itself catches a violating include in any sub-folder, angle-bracket includes
# and forward declarations.
add_test(NAME Layering.CheckerCatchesEveryKindOfViolation
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/check_layering.py --self-test)

# The sweep plots mark failed points and contact-network changes and never join a line across
# them (checked on matplotlib's objects).
add_test(NAME Plot.SweepMarksFailuresAndNetworkChanges
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_sweep_plot.py ${CMAKE_SOURCE_DIR})

# The switch plot labels its threshold line and draws each switching time with its error bar.
add_test(NAME Plot.SwitchLabelsThresholdAndErrors
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_switch_plot.py ${CMAKE_SOURCE_DIR})

# Every configuration file grains writes is read back by grains nkk, by ASE and by a plain parser
# of the dialect (knob rows, wrapped theta, Time= and Temperature= in trajectory frames).
add_test(NAME Files.ConfigurationsReadBackByNkkAseAndAPlainParser
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_configurations.py
                 $<TARGET_FILE:grains> ${CMAKE_CURRENT_BINARY_DIR}/configurations_check)

# docs/reproduction.md's tables against a fresh run of the fast figures and `grains gain` (values
# and errors at the printed digits; run times not compared), and its rows against
# docs/paper_values.toml's.
add_test(NAME Docs.ReproductionTablesMatchAFreshRun
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_reproduction_tables.sh
                 $<TARGET_FILE:grains> ${CMAKE_SOURCE_DIR})

# Every plot kind on synthetic data: labels with units (the swept key's from summary.json), no
# empty or invisible legend entry, one colour and marker per curve, several labelled ticks on log
# axes, the switch plot's log time axis, PNG at 200 dpi and SVG (on matplotlib's objects).
add_test(NAME Plot.EveryKindLabelledWithUnitsAndCleanLegends
         COMMAND /usr/bin/python3 -m pytest -q -p no:cacheprovider
                 ${CMAKE_CURRENT_SOURCE_DIR}/plot_test.py)
