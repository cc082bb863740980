# Unit tests: one executable per file in unit/, each a CTest test labelled "unit".
file(GLOB FILMDEM_UNIT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/test_*.cpp)
foreach(src ${FILMDEM_UNIT_TESTS})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE filmdem_common filmdem_warnings)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/unit)
  add_test(NAME unit.${name} COMMAND ${name})
  set_tests_properties(unit.${name} PROPERTIES LABELS unit ENVIRONMENT "OMP_NUM_THREADS=2")
endforeach()
# The bridge lanes compiled as the engine compiles them (common/CMakeLists.txt), so that the test
# runs their vector clone.
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/unit/test_bridge_lanes.cpp
  ${CMAKE_CURRENT_SOURCE_DIR}/unit/test_pair_lanes.cpp PROPERTIES
  COMPILE_OPTIONS "-fno-math-errno;-fno-trapping-math")

# Tool tests: shell and Python scripts in tools/ that drive the built executables.
find_program(FILMDEM_SYSTEM_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT FILMDEM_SYSTEM_PYTHON)
  find_program(FILMDEM_SYSTEM_PYTHON NAMES python3)
endif()
file(GLOB FILMDEM_TOOL_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_*.sh
  ${CMAKE_CURRENT_SOURCE_DIR}/tools/test_*.py)
foreach(script ${FILMDEM_TOOL_TESTS})
  get_filename_component(name ${script} NAME_WE)
  get_filename_component(ext ${script} EXT)
  if(ext STREQUAL ".py")
    add_test(NAME tools.${name} COMMAND ${FILMDEM_SYSTEM_PYTHON} ${script} $<TARGET_FILE_DIR:convert>)
  else()
    add_test(NAME tools.${name} COMMAND bash ${script} $<TARGET_FILE_DIR:convert>)
  endif()
  set_tests_properties(tools.${name} PROPERTIES LABELS tools
    ENVIRONMENT "FILMDEM_SOURCE_DIR=${PROJECT_SOURCE_DIR};OMP_NUM_THREADS=2")
endforeach()

# Distributed runs (built with -DFILMDEM_MPI=ON): dem-run under mpirun against one process.
if(FILMDEM_MPI)
  add_test(NAME mpi.distributed_runs COMMAND ${FILMDEM_SYSTEM_PYTHON}
    ${CMAKE_CURRENT_SOURCE_DIR}/tools/distributed_runs.py $<TARGET_FILE_DIR:convert>)
  set_tests_properties(mpi.distributed_runs PROPERTIES LABELS mpi
    ENVIRONMENT "FILMDEM_SOURCE_DIR=${PROJECT_SOURCE_DIR};FILMDEM_MPIEXEC=${MPIEXEC_EXECUTABLE}")
endif()
