cmake_minimum_required(VERSION 3.25)
project(gici-fw VERSION 0.1.0 LANGUAGES C CXX)

# ---------------------------------------------------------------------------
# Build options
# ---------------------------------------------------------------------------
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(GICI_WERROR "Treat warnings in gici-fw code as errors" ON)
set(GICI_SANITIZE "" CACHE STRING "Sanitizer build: '' (none), 'address' (ASan+UBSan) or 'thread' (TSan)")
set_property(CACHE GICI_SANITIZE PROPERTY STRINGS "" address thread)
option(GICI_BUILD_TESTS "Build the unit, scenario and replay tests" ON)
set(GICI_TEST_ROOMS "core;hal;host;drivers;estimator;firmware;tools;realdata" CACHE STRING
    "Test executables to build: the rooms of test/unit plus 'realdata' (the TSan preset builds only
    the rooms that run threads)")
option(GICI_BUILD_BENCHMARKS "Build the Google Benchmark runners in tools/bench" ON)
set(GICI_SHARED_DATA_DIR "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH
    "Folder of real receiver/IMU/correction data read in place by tests and benchmarks")

option(GICI_USE_CCACHE "Compile through ccache when it is installed" ON)
if(GICI_USE_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  find_program(GICI_CCACHE_PROGRAM ccache)
  if(GICI_CCACHE_PROGRAM)
    set(CMAKE_C_COMPILER_LAUNCHER "${GICI_CCACHE_PROGRAM}")
    set(CMAKE_CXX_COMPILER_LAUNCHER "${GICI_CCACHE_PROGRAM}")
  endif()
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_SOURCE_DIR}/cmake")
include(GiciTargets)

# ---------------------------------------------------------------------------
# Dependencies (all from Debian; see scripts/install-deps.sh)
# ---------------------------------------------------------------------------
find_package(Threads REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
find_package(spdlog REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBSERIALPORT REQUIRED IMPORTED_TARGET libserialport)

if(GICI_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  # Debian ships GeographicLib's find module outside CMake's default path.
  list(APPEND CMAKE_MODULE_PATH /usr/share/cmake/geographiclib)
  find_package(GeographicLib REQUIRED)
  add_library(gici_geographiclib INTERFACE)
  target_include_directories(gici_geographiclib INTERFACE ${GeographicLib_INCLUDE_DIRS})
  target_link_libraries(gici_geographiclib INTERFACE ${GeographicLib_LIBRARIES})
  include(GoogleTest)
endif()
if(GICI_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

# ---------------------------------------------------------------------------
# Rooms (arrows: firmware -> drivers -> hal -> core; firmware -> estimator -> core;
#        host -> hal, drivers; tools -> everything but firmware)
# ---------------------------------------------------------------------------
add_subdirectory(core)
add_subdirectory(hal)
add_subdirectory(drivers)
add_subdirectory(estimator)
add_subdirectory(host)
add_subdirectory(firmware)
add_subdirectory(tools)
if(GICI_BUILD_TESTS)
  add_subdirectory(test)
endif()
