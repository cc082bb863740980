file(GLOB FILMDEM_COMMON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/dem/*.cpp)
add_library(filmdem_common STATIC ${FILMDEM_COMMON_SOURCES})
target_include_directories(filmdem_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  ${CMAKE_CURRENT_BINARY_DIR}/include)
target_include_directories(filmdem_common SYSTEM PUBLIC ${HDF5_INCLUDE_DIRS})
target_compile_definitions(filmdem_common PUBLIC ${HDF5_DEFINITIONS})
target_link_libraries(filmdem_common PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX Boost::program_options
  ${HDF5_C_LIBRARIES} PRIVATE filmdem_warnings)
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/version.hpp.in
  ${CMAKE_CURRENT_BINARY_DIR}/include/filmdem/version.hpp @ONLY)
