# granrheo_add_test_dir(<dir> <label> <libs...>)
# Every test_*.cpp in <dir> becomes one GoogleTest executable, registered with ctest
# under <label>. Files named test_*_slow.cpp get <label>_slow instead, and
# test_*_stability.cpp <label>_stability (ctest -L stability; CI runs all), and
# test_*_heavy.cpp <label>_heavy: campaigns of half an hour or more, which
# scripts/run-tests.sh leaves out unless GRANRHEO_HEAVY=1.
function(granrheo_add_test_dir dir label)
  file(GLOB sources CONFIGURE_DEPENDS ${dir}/test_*.cpp)
  foreach(src ${sources})
    get_filename_component(name ${src} NAME_WE)
    set(target ${label}_${name})
    add_executable(${target} ${src})
    target_link_libraries(${target} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main)
    # CLI tests run the real binary.
    target_compile_definitions(${target} PRIVATE GRANRHEO_BINARY="$<TARGET_FILE:granrheo>")
    add_dependencies(${target} granrheo)
    # One label per test: gtest_discover_tests writes PROPERTIES unquoted, so
    # a list "fitting;slow" would lose "slow". ctest -L takes a regex:
    # -L fitting matches fitting_slow, -L slow and -LE slow work too.
    set(labels ${label})
    set(extra)
    if(name MATCHES "_slow$")
      set(labels ${label}_slow)
    elseif(name MATCHES "_heavy$")
      set(labels ${label}_heavy)
      set(extra TIMEOUT 10800)
    elseif(name MATCHES "_stability$")
      set(labels ${label}_stability)
    endif()
    gtest_discover_tests(${target}
      TEST_PREFIX "${label}."
      # ctest -j runs tests side by side: with libgomp's default spin-wait an
      # oversubscribed 2-thread test can stall for a time slice per barrier.
      PROPERTIES LABELS "${labels}" ENVIRONMENT "OMP_WAIT_POLICY=passive" ${extra}
      DISCOVERY_TIMEOUT 60)
  endforeach()
endfunction()
