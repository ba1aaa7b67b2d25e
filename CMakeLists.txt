cmake_minimum_required(VERSION 3.16)
project(hexflow VERSION 0.1.0 LANGUAGES CXX)
if(POLICY CMP0110)
  cmake_policy(SET CMP0110 NEW)  # test names with spaces and colons
endif()

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

option(HEXFLOW_BUILD_TESTS "Build the test suite" ON)
option(HEXFLOW_BUILD_EXAMPLES "Build (and test) the example programs" ON)
option(HEXFLOW_BUILD_BENCH "Build the benchmarks in bench/" ON)

find_package(CGAL REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Boost REQUIRED)
find_package(Threads REQUIRED)
find_path(GLPK_INCLUDE_DIR glpk.h REQUIRED)
find_library(GLPK_LIBRARY glpk REQUIRED)
add_library(GLPK::GLPK UNKNOWN IMPORTED)
set_target_properties(GLPK::GLPK PROPERTIES IMPORTED_LOCATION "${GLPK_LIBRARY}"
                      INTERFACE_INCLUDE_DIRECTORIES "${GLPK_INCLUDE_DIR}")

set(HEXFLOW_WARNINGS -Wall -Wextra -Wno-unused-parameter)

# One static library per module, so that each can be built and tested alone.
# hexflow_io: file formats (no CGAL). hexflow_quality: metrics and statistics
# (CGAL kernel predicates only). hexflow_core: the LCC kernel and everything
# built on the combinatorial map.
function(hexflow_module name dir)
  file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/${dir}/*.cpp)
  if(srcs)
    add_library(${name} STATIC ${srcs})
    target_include_directories(${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
    target_compile_options(${name} PRIVATE ${HEXFLOW_WARNINGS})
  else() # a module still being written: headers only
    add_library(${name} INTERFACE)
    target_include_directories(${name} INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
  endif()
endfunction()

# Links a module to its dependencies whatever its kind (static or, while it
# has no source yet, interface).
function(hexflow_link name)
  get_target_property(kind ${name} TYPE)
  if(kind STREQUAL "INTERFACE_LIBRARY")
    target_link_libraries(${name} INTERFACE ${ARGN})
  else()
    target_link_libraries(${name} PUBLIC ${ARGN})
  endif()
endfunction()

hexflow_module(hexflow_io io)
hexflow_module(hexflow_mesh mesh)
hexflow_module(hexflow_quality quality)
hexflow_link(hexflow_quality hexflow_io CGAL::CGAL)
hexflow_module(hexflow_fairing fairing)
hexflow_link(hexflow_fairing hexflow_quality hexflow_mesh hexflow_io Eigen3::Eigen)
hexflow_module(hexflow_optimize optimize)
hexflow_link(hexflow_optimize hexflow_quality hexflow_mesh hexflow_io Eigen3::Eigen GLPK::GLPK)
hexflow_module(hexflow_core core)
hexflow_link(hexflow_core hexflow_quality hexflow_mesh hexflow_io CGAL::CGAL Eigen3::Eigen)

add_library(hexflow INTERFACE)
target_link_libraries(hexflow INTERFACE hexflow_core hexflow_optimize hexflow_fairing hexflow_quality hexflow_mesh hexflow_io)

file(GLOB cli_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/cli/*.cpp)
if(cli_srcs)
  add_executable(hexflow_cli ${cli_srcs})
  set_target_properties(hexflow_cli PROPERTIES OUTPUT_NAME hexflow)
  target_compile_options(hexflow_cli PRIVATE ${HEXFLOW_WARNINGS})
  target_link_libraries(hexflow_cli PRIVATE hexflow)
endif()

if(HEXFLOW_BUILD_TESTS)
  enable_testing()
  find_package(Catch2 REQUIRED)
  include(Catch)
  foreach(module core io mesh quality fairing optimize cli doc)
    file(GLOB tsrcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test/${module}/*.cpp)
    if(tsrcs)
      add_executable(test_${module} ${tsrcs})
      target_include_directories(test_${module} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/test)
      target_link_libraries(test_${module} PRIVATE hexflow Catch2::Catch2WithMain)
      target_compile_definitions(test_${module} PRIVATE HEXFLOW_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
      if(TARGET hexflow_cli)
        target_compile_definitions(test_${module} PRIVATE HEXFLOW_CLI="$<TARGET_FILE:hexflow_cli>")
        add_dependencies(test_${module} hexflow_cli)
      endif()
      catch_discover_tests(test_${module} TEST_PREFIX "${module}: ")
    endif()
  endforeach()
endif()

if(HEXFLOW_BUILD_EXAMPLES)
  file(GLOB example_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/examples/*.cpp)
  foreach(src ${example_srcs})
    get_filename_component(ex ${src} NAME_WE)
    add_executable(example_${ex} ${src})
    target_link_libraries(example_${ex} PRIVATE hexflow)
    if(HEXFLOW_BUILD_TESTS)
      add_test(NAME "example: ${ex}" COMMAND example_${ex}
               WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
    endif()
  endforeach()
endif()

if(HEXFLOW_BUILD_BENCH AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
