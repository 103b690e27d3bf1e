# The one command, granrheo: subcommands map flags onto library calls.
file(GLOB GRANRHEO_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(granrheo ${GRANRHEO_APP_SOURCES})
target_link_libraries(granrheo PRIVATE granrheo_dem granrheo_fitting Boost::program_options)
# The README and scripts call build/granrheo: keep the binary at the top of the build tree.
set_target_properties(granrheo PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
if(MPI_C_FOUND)
  target_link_libraries(granrheo PRIVATE MPI::MPI_C)
  # The C API only: keep mpi.h from pulling in the deprecated C++ bindings.
  target_compile_definitions(granrheo PRIVATE GRANRHEO_WITH_MPI OMPI_SKIP_MPICXX MPICH_SKIP_MPICXX)
endif()
