# granrheo_dem: scene -> simulation -> time series -> steady-state measurements.
# Sources are globbed so that new contact pieces or observers need no edit here.
file(GLOB_RECURSE GRANRHEO_DEM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(granrheo_dem STATIC ${GRANRHEO_DEM_SOURCES})
target_link_libraries(granrheo_dem
  PUBLIC granrheo_options granrheo_version Eigen3::Eigen OpenMP::OpenMP_CXX GSL::gsl
         ${HDF5_CXX_LIBRARIES} ${HDF5_LIBRARIES})
target_include_directories(granrheo_dem PUBLIC ${HDF5_INCLUDE_DIRS})
# sqrt without errno: lets the contact-force loop vectorise (errno is never read).
target_compile_options(granrheo_dem PRIVATE -fno-math-errno)
