# The one command, granrheo: subcommands map flags onto library calls.
# Everything but main() is granrheo_app_lib, so the fuzz targets
# (tests/fuzz) can call the subcommands' parsers (e.g. ParseSimulate).
# app/workflow: what runs a case or a campaign (checkpoints, resume, warm
# starts, outputs and their rescue; sweeps; the reproduce stages, checks,
# report and figures); the commands in app/ parse, call it and print.
file(GLOB GRANRHEO_WORKFLOW_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/workflow/*.cpp)
add_library(granrheo_workflow STATIC ${GRANRHEO_WORKFLOW_SOURCES})
target_link_libraries(granrheo_workflow PUBLIC granrheo_dem granrheo_fitting)
if(MPI_C_FOUND)
  target_link_libraries(granrheo_workflow PUBLIC MPI::MPI_C)
  # The C API only: keep mpi.h from pulling in the deprecated C++ bindings.
  target_compile_definitions(granrheo_workflow PRIVATE GRANRHEO_WITH_MPI OMPI_SKIP_MPICXX MPICH_SKIP_MPICXX)
endif()
file(GLOB GRANRHEO_APP_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM GRANRHEO_APP_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
add_library(granrheo_app_lib STATIC ${GRANRHEO_APP_SOURCES})
target_link_libraries(granrheo_app_lib PUBLIC granrheo_workflow granrheo_dem granrheo_fitting Boost::program_options)
if(MPI_C_FOUND)
  target_link_libraries(granrheo_app_lib PUBLIC MPI::MPI_C)
  # The C API only: keep mpi.h from pulling in the deprecated C++ bindings.
  target_compile_definitions(granrheo_app_lib PRIVATE GRANRHEO_WITH_MPI OMPI_SKIP_MPICXX MPICH_SKIP_MPICXX)
endif()
add_executable(granrheo ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
target_link_libraries(granrheo PRIVATE granrheo_app_lib)
# The README and scripts call build/granrheo: keep the binary at the top of the build tree.
set_target_properties(granrheo PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
