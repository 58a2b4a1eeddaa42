# estimator: navigation math. Depends on core (and Eigen/Ceres/OpenCV) only:
# no device code, no threads. One sub-library per part (gnss/, later ins/,
# graph/, vision/) behind the gici_estimator umbrella.
add_library(gici_estimator INTERFACE)
foreach(part gnss graph ins timing vision)
  gici_globbed_library(gici_estimator_${part} ${CMAKE_CURRENT_SOURCE_DIR}/${part}
    PUBLIC_DEPS gici_core)
  target_link_libraries(gici_estimator INTERFACE gici_estimator_${part})
endforeach()

# The factor graph core runs on Ceres (Manifold API: builds on 2.1 and 2.2).
find_package(Ceres 2.1 REQUIRED)
target_link_libraries(gici_estimator_graph PUBLIC Ceres::ceres)
# RTK (estimator/gnss/rtk*) runs on the graph core.
target_link_libraries(gici_estimator_gnss PUBLIC gici_estimator_graph)
# The IMU factor (estimator/ins) is a residual block of the graph core.
target_link_libraries(gici_estimator_ins PUBLIC gici_estimator_graph)
# RTK tight coupling (estimator/ins rtk_ins) is a motion model of the RTK solver.
target_link_libraries(gici_estimator_ins PUBLIC gici_estimator_gnss)
# The visual factors (estimator/vision) are residual blocks of the graph core.
target_link_libraries(gici_estimator_vision PUBLIC gici_estimator_graph)
# The visual window (estimator/vision visual_window) augments the loosely
# coupled estimator's graph (ins::StateAugment).
target_link_libraries(gici_estimator_vision PUBLIC gici_estimator_ins)
# The visual frontend (estimator/vision) tracks corners with OpenCV; its
# headers do not expose OpenCV.
find_package(OpenCV REQUIRED COMPONENTS core imgproc video calib3d)
target_link_libraries(gici_estimator_vision PRIVATE ${OpenCV_LIBS})
target_include_directories(gici_estimator_vision SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
