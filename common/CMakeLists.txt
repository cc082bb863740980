file(GLOB FILMDEM_COMMON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/src/dem/*.cpp)
# The communicator: MPI when built with FILMDEM_MPI, otherwise the one-process stand-in.
if(FILMDEM_MPI)
  list(APPEND FILMDEM_COMMON_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/parallel/mpi.cpp)
else()
  list(APPEND FILMDEM_COMMON_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/parallel/serial.cpp)
endif()
add_library(filmdem_common STATIC ${FILMDEM_COMMON_SOURCES})
# The pair loop: sqrt inline, without the branch to the library call that sets errno (nothing reads
# errno after a math function; the results are the same bits), and its lanes (pair_lanes.hpp)
# vectorised as one loop without branches (-fno-trapping-math, as for the bridges below).
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/dem/engine_forces.cpp PROPERTIES
  COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math")
# The bridge lanes (sinter_bridge_lanes.hpp) vectorise only as one loop without branches: the
# compiler may then compute a division or product of a lane whose result a select discards, which
# -fno-trapping-math allows (nothing here unmasks floating-point traps or reads the exception
# flags; each operation still rounds as before: bench/bitcheck.sh finds the same bits).
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/src/dem/engine_bridges.cpp PROPERTIES
  COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math")
target_include_directories(filmdem_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
  ${CMAKE_CURRENT_BINARY_DIR}/include)
target_include_directories(filmdem_common SYSTEM PUBLIC ${HDF5_INCLUDE_DIRS})
target_compile_definitions(filmdem_common PUBLIC ${HDF5_DEFINITIONS})
target_link_libraries(filmdem_common PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX Boost::program_options
  ${HDF5_C_LIBRARIES} PRIVATE ZLIB::ZLIB filmdem_warnings)
if(FILMDEM_MPI)
  target_link_libraries(filmdem_common PUBLIC MPI::MPI_CXX)
  target_compile_definitions(filmdem_common PUBLIC FILMDEM_MPI=1)
endif()
configure_file(${CMAKE_CURRENT_SOURCE_DIR}/version.hpp.in
  ${CMAKE_CURRENT_BINARY_DIR}/include/filmdem/version.hpp @ONLY)
