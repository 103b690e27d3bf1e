# granrheo_fitting: dataset -> fit -> comparison table. Never includes dem/.
file(GLOB_RECURSE GRANRHEO_FITTING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_library(granrheo_fitting STATIC ${GRANRHEO_FITTING_SOURCES})
target_link_libraries(granrheo_fitting
  PUBLIC granrheo_options Eigen3::Eigen Ceres::ceres GSL::gsl
         ${HDF5_CXX_LIBRARIES} ${HDF5_LIBRARIES})
target_include_directories(granrheo_fitting PUBLIC ${HDF5_INCLUDE_DIRS})
