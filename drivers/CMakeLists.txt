# drivers: one sub-library per chip or protocol; each depends on hal interfaces
# and core only, never on a backend.
add_library(gici_drivers INTERFACE)
foreach(driver framing tersus uart_stream rtcm3 rinex products solution ubx ntrip imu_log bmi088 nav_export mt9v034)
  gici_globbed_library(gici_drivers_${driver} ${CMAKE_CURRENT_SOURCE_DIR}/${driver}
    PUBLIC_DEPS gici_hal gici_core)
  target_link_libraries(gici_drivers INTERFACE gici_drivers_${driver})
endforeach()

# The stream framers (RTCM 3, OEM4, UBX) share the byte window and drop accounting of framing/.
foreach(framer rtcm3 tersus ubx)
  target_link_libraries(gici_drivers_${framer} PUBLIC gici_drivers_framing)
endforeach()

# RINEX / CRINEX file readers read gzip-compressed files in place.
find_package(ZLIB REQUIRED)
target_link_libraries(gici_drivers_rinex PRIVATE ZLIB::ZLIB)

# Precise products (SP3, clock, ANTEX, SINEX) read their files through the RINEX text source.
target_link_libraries(gici_drivers_products PUBLIC gici_drivers_rinex)

# u-blox SFRBX GPS subframes are decoded by the LNAV decoder of the OEM4 driver.
target_link_libraries(gici_drivers_ubx PRIVATE gici_drivers_tersus)

# The IMU-rate export's record uses the OEM4 CRC-32; its NMEA goes through the solution writer.
target_link_libraries(gici_drivers_nav_export PRIVATE gici_drivers_tersus PUBLIC gici_drivers_solution)
