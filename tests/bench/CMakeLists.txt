# Benchmarks (not tests): granrheo_bench prints ns per particle-step.
file(GLOB GRANRHEO_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
if(GRANRHEO_BENCH_SOURCES)
  add_executable(granrheo_bench ${GRANRHEO_BENCH_SOURCES})
  target_link_libraries(granrheo_bench PRIVATE granrheo_dem)
  target_compile_definitions(granrheo_bench PRIVATE
    GRANRHEO_LAMMPS_DECK_DIR="${CMAKE_CURRENT_SOURCE_DIR}/lammps")
else()
  add_custom_target(granrheo_bench)
endif()

# granrheo_pareto scores a study's run files: error of mu and phi against CPU
# time, per setting (tests/bench/README.md, "Run time against error").
add_executable(granrheo_pareto ${CMAKE_CURRENT_SOURCE_DIR}/pareto/pareto_main.cpp)
target_link_libraries(granrheo_pareto PRIVATE granrheo_app_lib granrheo_dem)
