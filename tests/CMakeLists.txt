include(${CMAKE_SOURCE_DIR}/cmake/GranrheoTests.cmake)
# Unit tests mirror the tree; validation holds physics and rheology checks.
granrheo_add_test_dir(${CMAKE_CURRENT_SOURCE_DIR}/dem dem granrheo_dem)
granrheo_add_test_dir(${CMAKE_CURRENT_SOURCE_DIR}/fitting fitting granrheo_fitting)
granrheo_add_test_dir(${CMAKE_CURRENT_SOURCE_DIR}/validation validation granrheo_dem granrheo_fitting)
granrheo_add_test_dir(${CMAKE_CURRENT_SOURCE_DIR}/app app granrheo_dem granrheo_fitting)
