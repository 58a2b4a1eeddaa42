# core: the vocabulary every room shares (time, geodesy, ids, constants, config,
# logging, rings, result type). Depends on nothing of ours.
file(GLOB GICI_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
gici_library(gici_core
  SOURCES ${GICI_CORE_SOURCES}
  PUBLIC_DEPS Eigen3::Eigen fmt::fmt spdlog::spdlog yaml-cpp Threads::Threads)

# The allocation counter replaces the global operator new/delete of whatever
# executable links it; it is linked into tests, benchmarks and the firmware
# (whose threads report their allocations), never into a library that other
# programs use.
add_library(gici_alloc_counter STATIC ${CMAKE_CURRENT_SOURCE_DIR}/alloc/alloc_counter.cpp)
target_include_directories(gici_alloc_counter PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
gici_target_flags(gici_alloc_counter)
