# gici-sim: the scenario simulator (host/sim/scenario) on the command line.
add_executable(gici-sim main.cpp)
target_link_libraries(gici-sim PRIVATE gici_scenario CLI11::CLI11)
target_compile_definitions(gici-sim PRIVATE GICI_DEFAULT_NAV="${GICI_SHARED_DATA_DIR}/rtk-kamakura/SEPT2650.21P")
gici_target_flags(gici-sim)
