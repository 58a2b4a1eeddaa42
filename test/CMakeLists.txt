# The folders the tests read (see support/gici_test_paths.hpp).
add_library(gici_test_paths STATIC support/test_paths.cpp)
target_compile_definitions(gici_test_paths PRIVATE
  GICI_TEST_SHARED_DATA_DIR="${GICI_SHARED_DATA_DIR}"
  GICI_TEST_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  GICI_TEST_BINARY_DIR="${CMAKE_BINARY_DIR}")
# Cross-builds: tests that start a binary of this build do it through the emulator
# (support/gici_test_emulator.hpp); empty natively.
string(REPLACE ";" " " GICI_TEST_EMULATOR "${CMAKE_CROSSCOMPILING_EMULATOR}")
target_compile_definitions(gici_test_paths PRIVATE GICI_TEST_EMULATOR="${GICI_TEST_EMULATOR}")
gici_target_flags(gici_test_paths)

# One GoogleTest executable per room; each file under test/unit/<room>/ joins it.
function(gici_room_tests room)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  if(NOT room IN_LIST GICI_TEST_ROOMS)
    return()
  endif()
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/${room}/*.cpp)
  if(sources)
    gici_test(gici_${room}_tests SOURCES ${sources} DEPS ${ARG_DEPS} LABELS ${room})
  endif()
endfunction()

gici_room_tests(core DEPS gici_core gici_alloc_counter gici_geographiclib)
gici_room_tests(hal DEPS gici_hal gici_hal_linux gici_alloc_counter)
gici_room_tests(host DEPS gici_sim gici_scenario gici_alloc_counter)
gici_room_tests(drivers DEPS gici_drivers gici_sim gici_hal_linux gici_alloc_counter)
gici_room_tests(estimator DEPS gici_estimator gici_sim gici_alloc_counter gici_geographiclib)
if(TARGET gici_estimator_tests)
  # The visual frontend's tests make and read images with OpenCV.
  find_package(OpenCV REQUIRED COMPONENTS core imgproc videoio)
  target_link_libraries(gici_estimator_tests PRIVATE ${OpenCV_LIBS})
  target_include_directories(gici_estimator_tests SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
endif()
gici_room_tests(firmware DEPS gici_firmware gici_sim gici_replay gici_alloc_counter)
gici_room_tests(tools DEPS gici_eval gici_drivers_solution gici_tool_convert gici_drivers_rinex
                            gici_tool_pos gici_scenario gici_alloc_counter)
if(TARGET gici_tools_tests)
  # The command-line tests run the real binary.
  add_dependencies(gici_tools_tests gici-eval gici-convert gici-pos)
endif()
if(TARGET gici_firmware_tests)
  # The command-line tests run the real binary.
  add_dependencies(gici_firmware_tests gici-fw gici-pos gici-sim gici-convert)
endif()

add_subdirectory(arch)
add_subdirectory(fuzz)

# Tests of whole pipelines on the real data in GICI_SHARED_DATA_DIR.
file(GLOB GICI_REALDATA_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/realdata/*.cpp)
if(GICI_REALDATA_SOURCES AND "realdata" IN_LIST GICI_TEST_ROOMS)
  gici_test(gici_realdata_tests SOURCES ${GICI_REALDATA_SOURCES}
            DEPS gici_tool_pos gici_drivers_ubx gici_drivers_imu_log gici_drivers_rtcm3 gici_scenario
                 gici_alloc_counter LABELS realdata)
  # The gici-pos command-line tests run the real binary.
  add_dependencies(gici_realdata_tests gici-pos gici-sim gici-ssr)
endif()

# gici-fw --profile and tools/profile-report (python3 + matplotlib from Debian).
# The replay runs in scaled real time; a sanitizer build or an emulator makes
# the estimator several times slower, so those builds replay at 4x rather than
# 20x (at 20x an ASan estimator needs about the whole wall time and the
# receiver ring overflows, as it should: counted).
if("tools" IN_LIST GICI_TEST_ROOMS AND TARGET gici-fw AND TARGET gici-sim)
  if(GICI_SANITIZE OR CMAKE_CROSSCOMPILING)
    set(GICI_PROFILE_TEST_SPEED 4)
  else()
    set(GICI_PROFILE_TEST_SPEED 20)
  endif()
  add_test(NAME tools.profile_report
           COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/tools/profile_report_test.py
                   $<TARGET_FILE:gici-sim> $<TARGET_FILE:gici-fw>
                   ${CMAKE_SOURCE_DIR}/tools/profile-report
                   ${CMAKE_CURRENT_BINARY_DIR}/profile_report_test ${GICI_PROFILE_TEST_SPEED}
                   ${CMAKE_CROSSCOMPILING_EMULATOR})
  set_tests_properties(tools.profile_report PROPERTIES LABELS tools TIMEOUT 600)
endif()
