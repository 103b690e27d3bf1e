include(${CMAKE_SOURCE_DIR}/cmake/GranrheoTests.cmake)
# Unit tests mirror the tree; validation holds physics and rheology checks.
# common/: the header-only pieces every folder uses (format.hpp).
granrheo_add_test_dir(${CMAKE_CURRENT_SOURCE_DIR}/common common granrheo_options)
granrheo_add_test_dir(${CMAKE_CURRENT_SOURCE_DIR}/dem dem granrheo_dem)
granrheo_add_test_dir(${CMAKE_CURRENT_SOURCE_DIR}/fitting fitting granrheo_fitting)
granrheo_add_test_dir(${CMAKE_CURRENT_SOURCE_DIR}/validation validation granrheo_workflow granrheo_dem granrheo_fitting)
# app/: the CLI through the real binary; test_report_browser renders report.html in
# headless Chromium (Debian's chromium, which scripts/ensure-deps.sh installs) and
# fails, not skips, without it.
granrheo_add_test_dir(${CMAKE_CURRENT_SOURCE_DIR}/app app granrheo_app_lib)
granrheo_add_test_dir(${CMAKE_CURRENT_SOURCE_DIR}/app/workflow workflow granrheo_workflow)
# The install test runs `cmake --install` of this build tree to a temporary prefix.
target_compile_definitions(app_test_data_dir PRIVATE GRANRHEO_CMAKE="${CMAKE_COMMAND}"
                           GRANRHEO_BUILD_DIR="${CMAKE_BINARY_DIR}")
# The sweep's MPI mode, only when the binary has it: mpirun -n 2 against one process.
if(MPI_C_FOUND AND MPIEXEC_EXECUTABLE)
  add_executable(app_test_sweep_mpi ${CMAKE_CURRENT_SOURCE_DIR}/app/mpi_test_sweep.cpp)
  target_link_libraries(app_test_sweep_mpi PRIVATE GTest::gtest GTest::gtest_main)
  target_include_directories(app_test_sweep_mpi PRIVATE ${CMAKE_SOURCE_DIR})
  target_compile_definitions(app_test_sweep_mpi PRIVATE GRANRHEO_BINARY="$<TARGET_FILE:granrheo>"
                             GRANRHEO_MPIEXEC="${MPIEXEC_EXECUTABLE}")
  add_dependencies(app_test_sweep_mpi granrheo)
  gtest_discover_tests(app_test_sweep_mpi TEST_PREFIX "app." PROPERTIES LABELS app
                       ENVIRONMENT "OMP_WAIT_POLICY=passive" DISCOVERY_TIMEOUT 60)
endif()

# The unit tests scripts/run-sanitized-tests.sh builds under ASan + UBSan: dem,
# fitting and app/workflow, not the _slow ones nor the two Monte Carlo coverage campaigns
# (they rerun paths the other fitting tests cover, thousands of times). One
# target, so that its test binaries compile side by side (several --target
# goals are built one after another).
add_custom_target(sanitized_unit_tests)
foreach(pair dem:dem fitting:fitting app/workflow:workflow)
  string(REPLACE ":" ";" pair ${pair})
  list(GET pair 0 dir)
  list(GET pair 1 label)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/test_*.cpp)
  foreach(src ${sources})
    get_filename_component(name ${src} NAME_WE)
    if(NOT name MATCHES "_slow$" AND NOT name STREQUAL "test_coverage" AND NOT name STREQUAL "test_pipeline_coverage")
      add_dependencies(sanitized_unit_tests ${label}_${name})
    endif()
  endforeach()
endforeach()
