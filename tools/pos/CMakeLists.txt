# gici-pos: post-processing with the estimators of the project. The pipeline
# is a library so the real-data tests run exactly what the command runs.
add_library(gici_tool_pos STATIC pos_pipeline.cpp pos_config.cpp lc_pipeline.cpp ssr_feed.cpp
                          camera_input.cpp)
target_include_directories(gici_tool_pos PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(gici_tool_pos PUBLIC gici_estimator gici_drivers_rinex gici_drivers_products
                      gici_drivers_solution gici_drivers_imu_log gici_drivers_rtcm3 gici_scenario
                      gici_core)
target_compile_definitions(gici_tool_pos PRIVATE GICI_VERSION="${PROJECT_VERSION}")
gici_target_flags(gici_tool_pos)

add_executable(gici-pos main.cpp)
target_link_libraries(gici-pos PRIVATE gici_tool_pos CLI11::CLI11)
target_compile_definitions(gici-pos PRIVATE GICI_VERSION="${PROJECT_VERSION}")
gici_target_flags(gici-pos)
