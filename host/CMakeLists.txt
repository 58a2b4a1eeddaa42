# host/sim: the simulated HAL backend (sim clock, byte-stream UART, register
# models behind SPI/I2C, camera, PPS, CAN) used by tests and HIL replay.
gici_globbed_library(gici_sim ${CMAKE_CURRENT_SOURCE_DIR}/sim PUBLIC_DEPS gici_hal gici_core)

# host/replay: turns recorded data into schedules for the simulated devices
# (hardware-in-loop replay). Uses the drivers' framers to find message times.
gici_globbed_library(gici_replay ${CMAKE_CURRENT_SOURCE_DIR}/replay
  PUBLIC_DEPS gici_sim gici_drivers gici_core)

# host/sim/scenario: the scenario simulator (truth trajectory, IMU, GNSS rover and
# base observations of real satellites, scene profiles) behind gici-sim. It uses
# the estimator's earth, orbit and atmosphere models, so simulated data are
# consistent with what the estimators assume.
gici_globbed_library(gici_scenario ${CMAKE_CURRENT_SOURCE_DIR}/sim/scenario
  PUBLIC_DEPS gici_estimator gici_drivers_rinex gici_drivers_solution gici_core)
