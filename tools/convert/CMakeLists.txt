# gici-convert: streams and RINEX into RINEX 3.04; RINEX into RTCM 3 MSM.
gici_library(gici_tool_convert SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/convert.cpp
  INCLUDE_DIR ${CMAKE_CURRENT_SOURCE_DIR}
  PUBLIC_DEPS gici_core
  PRIVATE_DEPS gici_drivers_rtcm3 gici_drivers_tersus gici_drivers_ubx gici_drivers_rinex)
add_executable(gici-convert ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
target_link_libraries(gici-convert PRIVATE gici_tool_convert CLI11::CLI11)
gici_target_flags(gici-convert)
