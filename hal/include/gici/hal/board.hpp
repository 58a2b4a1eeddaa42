// Board wiring as data: a table of named devices and how each is reached.
//
// Drivers never see a device path: the firmware looks a device up by name
// ("imu_accel") and hands the driver an opened handle (see backend.hpp).
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "gici/core/result.hpp"

namespace gici::hal {

struct SpiConfig {
  std::string path;  // /dev/spidevB.C
  std::uint32_t speed_hz = 0;
  std::uint8_t mode = 0;  // SPI mode 0..3 (CPOL << 1 | CPHA)
  std::uint8_t bits_per_word = 8;
};

struct I2cConfig {
  std::string path;          // /dev/i2c-N
  std::uint8_t address = 0;  // 7-bit
};

struct UartConfig {
  std::string path;        // /dev/ttyXN
  std::uint32_t baud = 0;  // 8N1, no flow control
};

struct CameraConfig {
  std::string path;  // /dev/videoN, V4L2 capture, GREY
  std::uint32_t width_px = 752;
  std::uint32_t height_px = 480;
  std::uint32_t buffer_count = 4;
};

struct PpsConfig {
  std::string path;  // /dev/ppsN
};

struct CanConfig {
  std::string interface_name;  // SocketCAN interface, e.g. can0
};

using DeviceConfig =
    std::variant<SpiConfig, I2cConfig, UartConfig, CameraConfig, PpsConfig, CanConfig>;

enum class DeviceKind : std::uint8_t { kSpi, kI2c, kUart, kCamera, kPps, kCan };

// "spi", "i2c", "uart", "v4l2", "pps", "can".
[[nodiscard]] std::string_view device_kind_name(DeviceKind kind) noexcept;

struct DeviceEntry {
  std::string name;
  DeviceConfig config;

  [[nodiscard]] DeviceKind kind() const noexcept { return static_cast<DeviceKind>(config.index()); }
  // The device node, or the interface name for CAN.
  [[nodiscard]] std::string_view path() const noexcept;
};

// One line such as "imu_accel: spi /dev/spidev0.0 @ 10000000 Hz mode 0".
[[nodiscard]] std::string describe(const DeviceEntry& entry);

class BoardDescription {
 public:
  explicit BoardDescription(std::string board_name) : name_(std::move(board_name)) {}

  // Adds a device; fails on a duplicate or empty name or an impossible setting
  // (SPI mode > 3, zero speed or baud, I2C address > 0x7f, fewer than 2 camera
  // buffers, empty path).
  Status add(std::string device_name, DeviceConfig config);

  // Looks a device up by name; the error names the board and the unknown device.
  [[nodiscard]] Result<const DeviceEntry*> find(std::string_view device_name) const;

  // Typed look-ups: also fail when the device is of another kind.
  [[nodiscard]] Result<const SpiConfig*> spi(std::string_view device_name) const;
  [[nodiscard]] Result<const I2cConfig*> i2c(std::string_view device_name) const;
  [[nodiscard]] Result<const UartConfig*> uart(std::string_view device_name) const;
  [[nodiscard]] Result<const CameraConfig*> camera(std::string_view device_name) const;
  [[nodiscard]] Result<const PpsConfig*> pps(std::string_view device_name) const;
  [[nodiscard]] Result<const CanConfig*> can(std::string_view device_name) const;

  [[nodiscard]] std::span<const DeviceEntry> devices() const noexcept { return devices_; }
  [[nodiscard]] std::string_view name() const noexcept { return name_; }

 private:
  template <typename Config>
  Result<const Config*> find_as(std::string_view device_name, DeviceKind wanted) const;

  std::string name_;
  std::vector<DeviceEntry> devices_;
};

// The GICI board: BMI088 on spidev0.0 (accel) / spidev0.1 (gyro) at 10 MHz
// mode 0, MT9V034 on /dev/video0 (752x480 GREY) with its registers on
// /dev/i2c-1 at 0x48, GNSS receiver on /dev/ttyS1 at 460800 baud, the
// navigation record output on /dev/ttyS2 at 921600 baud, NMEA on /dev/ttyS3 at
// 115200 baud, PPS on /dev/pps0, CAN on can0.
[[nodiscard]] BoardDescription gici_board();

}  // namespace gici::hal
