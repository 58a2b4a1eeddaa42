# gici-ssr: RTCM 3 SSR corrections (orbit + clock) computed from precise products.
gici_library(gici_tool_ssr SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/ssr_tool.cpp
  INCLUDE_DIR ${CMAKE_CURRENT_SOURCE_DIR}
  PUBLIC_DEPS gici_core
  PRIVATE_DEPS gici_estimator_gnss gici_drivers_rtcm3 gici_drivers_rinex gici_drivers_products)
add_executable(gici-ssr ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
target_link_libraries(gici-ssr PRIVATE gici_tool_ssr CLI11::CLI11)
gici_target_flags(gici-ssr)
