cmake_minimum_required(VERSION 3.22)
project(granrheo VERSION 0.1.0 LANGUAGES C CXX)  # C: FindHDF5 probes its C library

# Release by default: the DEM inner loop is unusable at -O0.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(GRANRHEO_NATIVE "Compile for the build machine's CPU (-march=native)" ON)
option(GRANRHEO_BUILD_TESTS "Build the GoogleTest suite" ON)
option(GRANRHEO_BUILD_BENCH "Build the benchmark target" ON)
# libFuzzer targets with AddressSanitizer and UBSan (clang only; scripts/run-fuzz.sh).
option(GRANRHEO_FUZZ "Build the libFuzzer targets in tests/fuzz (clang)" OFF)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres REQUIRED)
find_package(GSL REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C CXX)
find_package(Boost REQUIRED COMPONENTS program_options)
find_package(OpenMP REQUIRED COMPONENTS CXX)
# Optional: `mpirun -n R granrheo sweep` hands cases to ranks (Debian libopenmpi-dev).
# Without an MPI library the binary builds and runs as before.
option(GRANRHEO_WITH_MPI "Build the sweep's MPI mode when an MPI library is found" ON)
if(GRANRHEO_WITH_MPI)
  find_package(MPI COMPONENTS C)
endif()

# Version string recorded in every output file, so results can be traced to code.
# git describe runs at every build, not only at configure time.
set(GRANRHEO_VERSION_CPP ${CMAKE_BINARY_DIR}/generated/version.cpp)
configure_file(cmake/version.hpp.in ${CMAKE_BINARY_DIR}/generated/granrheo/version.hpp @ONLY)
set(GRANRHEO_WRITE_VERSION ${CMAKE_COMMAND} -DSRC=${CMAKE_SOURCE_DIR} -DOUT=${GRANRHEO_VERSION_CPP}
    -P ${CMAKE_SOURCE_DIR}/cmake/write_version.cmake)
execute_process(COMMAND ${GRANRHEO_WRITE_VERSION})
add_custom_target(granrheo_version_stamp ALL COMMAND ${GRANRHEO_WRITE_VERSION}
                  BYPRODUCTS ${GRANRHEO_VERSION_CPP} VERBATIM)

add_library(granrheo_options INTERFACE)
target_compile_options(granrheo_options INTERFACE -Wall -Wextra -Wpedantic)
if(GRANRHEO_NATIVE)
  target_compile_options(granrheo_options INTERFACE -march=native)
endif()
target_include_directories(granrheo_options INTERFACE
  ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/generated)
target_compile_definitions(granrheo_options INTERFACE
  GRANRHEO_SOURCE_DIR="${CMAKE_SOURCE_DIR}")

add_library(granrheo_version STATIC ${GRANRHEO_VERSION_CPP})
target_link_libraries(granrheo_version PUBLIC granrheo_options)
add_dependencies(granrheo_version granrheo_version_stamp)

add_subdirectory(dem)
add_subdirectory(fitting)
add_subdirectory(app)

# `cmake --install build --prefix P`: P/bin/granrheo finds its data in
# P/share/granrheo/data (common/data_dir.hpp), not in this checkout.
include(GNUInstallDirs)
install(TARGETS granrheo RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY data/paper data/plans data/reference DESTINATION ${CMAKE_INSTALL_DATADIR}/granrheo/data)

if(GRANRHEO_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "GRANRHEO_FUZZ needs clang (CXX=clang++)")
  endif()
  # Instrument our own code (the libraries stay as Debian built them).
  target_compile_options(granrheo_options INTERFACE
    -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  target_link_options(granrheo_options INTERFACE -fsanitize=address,undefined)
  add_subdirectory(tests/fuzz)
endif()
if(GRANRHEO_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
if(GRANRHEO_BUILD_BENCH)
  add_subdirectory(tests/bench)
endif()
