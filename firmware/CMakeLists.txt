# firmware: gici-fw — board description, thread table, wiring, main loop.
# gici_alloc_counter: each firmware thread reports the heap allocations of its
# run (the report and --profile), so a replay shows the real-time threads
# allocate nothing.
gici_globbed_library(gici_firmware ${CMAKE_CURRENT_SOURCE_DIR}
  PUBLIC_DEPS gici_drivers gici_estimator gici_hal gici_hal_linux gici_sim gici_replay gici_scenario gici_core
              gici_alloc_counter
  PRIVATE_DEPS CLI11::CLI11)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
  add_executable(gici-fw ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
  target_link_libraries(gici-fw PRIVATE gici_firmware CLI11::CLI11)
  target_compile_definitions(gici-fw PRIVATE
    GICI_DEFAULT_REPLAY="${CMAKE_SOURCE_DIR}/data/sample/oemv_200911218.gps")
  gici_target_flags(gici-fw)
endif()
