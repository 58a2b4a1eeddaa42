# Google Benchmark runners (*_bench.cpp); `tools/bench/run` builds and runs them.
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
foreach(source ${bench_sources})
  get_filename_component(stem ${source} NAME_WE)
  add_executable(gici_${stem} ${source})
  target_link_libraries(gici_${stem} PRIVATE gici_core gici_drivers gici_sim gici_estimator
                        benchmark::benchmark benchmark::benchmark_main)
  target_compile_definitions(gici_${stem} PRIVATE GICI_SHARED_DATA_DIR="${GICI_SHARED_DATA_DIR}")
  gici_target_flags(gici_${stem})
endforeach()

# The PPS clock model over a simulated hour (tools/bench/pps-clock runs it).
add_executable(gici_pps_clock pps_clock_main.cpp)
target_link_libraries(gici_pps_clock PRIVATE gici_estimator_timing gici_sim)
gici_target_flags(gici_pps_clock)

# The IMU-rate export benchmark runs the firmware's ExportStage.
target_link_libraries(gici_export_bench PRIVATE gici_firmware)

# The visual frontend benchmark reads its frames with OpenCV.
find_package(OpenCV REQUIRED COMPONENTS core imgproc videoio)
target_link_libraries(gici_vision_frontend_bench PRIVATE ${OpenCV_LIBS})
target_include_directories(gici_vision_frontend_bench SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
