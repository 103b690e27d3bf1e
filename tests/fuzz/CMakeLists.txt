# libFuzzer targets (clang, -DGRANRHEO_FUZZ=ON; see scripts/run-fuzz.sh). Each
# fuzz_<name>.cpp is one target; its seed corpus is corpus/<name>/. Every
# target links the app library (ParseSimulate), which brings granrheo_dem
# (HDF5 run files) and granrheo_fitting.
file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fuzz_*.cpp)
foreach(src ${sources})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE granrheo_app_lib granrheo_dem granrheo_fitting)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
endforeach()
# One goal for scripts/run-fuzz.sh: `cmake --build --target a b c` builds the
# goals one after another (each single-file, so -j has nothing to share);
# one target that depends on all of them compiles them side by side.
add_custom_target(fuzz_all)
foreach(src ${sources})
  get_filename_component(name ${src} NAME_WE)
  add_dependencies(fuzz_all ${name})
endforeach()
