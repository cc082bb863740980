cmake_minimum_required(VERSION 3.18)
project(filmdem VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(FILMDEM_NATIVE "Optimise for the build machine (-march=native)" OFF)
option(FILMDEM_CPU_DISPATCH
  "The step's passes compiled for x86-64-v4, v3 and the baseline, chosen at load time" ON)
option(FILMDEM_WERROR "Treat warnings as errors" OFF)
set(FILMDEM_SANITIZE "" CACHE STRING "Sanitizers to enable, e.g. address;undefined")
option(FILMDEM_BUILD_TESTS "Build the CTest suite" ON)
option(FILMDEM_MPI "Build dem-run for distributed runs with MPI (mpirun/srun)" OFF)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(Boost 1.67 REQUIRED COMPONENTS program_options)
# gzip-compressed text inputs (LAMMPS dump custom/gz); zlib is already a dependency of HDF5.
find_package(ZLIB REQUIRED)
if(FILMDEM_MPI)
  find_package(MPI REQUIRED COMPONENTS CXX)
endif()

add_library(filmdem_warnings INTERFACE)
target_compile_options(filmdem_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
  -Wno-sign-conversion $<$<BOOL:${FILMDEM_WERROR}>:-Werror>)
# No fused multiply-adds: every instruction-set level (FILMDEM_CPU_DISPATCH, FILMDEM_NATIVE) gives
# the baseline's bits (common/include/filmdem/dem/cpu_clones.hpp).
target_compile_options(filmdem_warnings INTERFACE -ffp-contract=off)
if(FILMDEM_NATIVE)
  target_compile_options(filmdem_warnings INTERFACE -march=native)
elseif(FILMDEM_CPU_DISPATCH AND NOT FILMDEM_SANITIZE)
  target_compile_definitions(filmdem_warnings INTERFACE FILMDEM_CPU_DISPATCH=1)
endif()
if(FILMDEM_SANITIZE)
  string(REPLACE ";" "," _san "${FILMDEM_SANITIZE}")
  target_compile_options(filmdem_warnings INTERFACE -fsanitize=${_san} -fno-omit-frame-pointer
    -fno-sanitize-recover=all)
  target_link_options(filmdem_warnings INTERFACE -fsanitize=${_san})
endif()

add_subdirectory(common)
foreach(tool convert gen-aggregates deposit porosity psd fragments dem-run)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/tools/${tool}/main.cpp)
    add_executable(${tool} tools/${tool}/main.cpp)
    target_link_libraries(${tool} PRIVATE filmdem_common filmdem_warnings)
    install(TARGETS ${tool} RUNTIME DESTINATION bin)
  endif()
endforeach()

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()

if(FILMDEM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
