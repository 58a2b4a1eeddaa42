#include "gici/hal/board.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <iterator>

namespace gici::hal {
namespace {

template <class... Ts>
struct Overloaded : Ts... {
  using Ts::operator()...;
};
template <class... Ts>
Overloaded(Ts...) -> Overloaded<Ts...>;

Status check_config(const SpiConfig& c) {
  if (c.mode > 3)
    return make_error(Errc::kInvalidArgument, "spi mode {} is not 0..3", c.mode);
  if (c.speed_hz == 0)
    return make_error(Errc::kInvalidArgument, "spi speed is zero");
  if (c.bits_per_word == 0)
    return make_error(Errc::kInvalidArgument, "spi word size is zero");
  return Status::success();
}
Status check_config(const I2cConfig& c) {
  if (c.address > 0x7f) {
    return make_error(Errc::kInvalidArgument, "i2c address 0x{:x} is not 7-bit", c.address);
  }
  return Status::success();
}
Status check_config(const UartConfig& c) {
  if (c.baud == 0)
    return make_error(Errc::kInvalidArgument, "uart baud rate is zero");
  return Status::success();
}
Status check_config(const CameraConfig& c) {
  if (c.width_px == 0 || c.height_px == 0) {
    return make_error(Errc::kInvalidArgument, "camera size {}x{} is empty", c.width_px,
                      c.height_px);
  }
  if (c.buffer_count < 2) {
    return make_error(Errc::kInvalidArgument, "camera needs at least 2 buffers, not {}",
                      c.buffer_count);
  }
  return Status::success();
}
Status check_config(const PpsConfig&) {
  return Status::success();
}
Status check_config(const CanConfig&) {
  return Status::success();
}

}  // namespace

std::string_view device_kind_name(DeviceKind kind) noexcept {
  switch (kind) {
    case DeviceKind::kSpi:
      return "spi";
    case DeviceKind::kI2c:
      return "i2c";
    case DeviceKind::kUart:
      return "uart";
    case DeviceKind::kCamera:
      return "v4l2";
    case DeviceKind::kPps:
      return "pps";
    case DeviceKind::kCan:
      return "can";
  }
  return "unknown";
}

std::string_view DeviceEntry::path() const noexcept {
  return std::visit(
      Overloaded{[](const CanConfig& c) -> std::string_view { return c.interface_name; },
                 [](const auto& c) -> std::string_view { return c.path; }},
      config);
}

std::string describe(const DeviceEntry& entry) {
  const std::string head =
      fmt::format("{}: {} {}", entry.name, device_kind_name(entry.kind()), entry.path());
  return std::visit(
      Overloaded{
          [&](const SpiConfig& c) {
            return fmt::format("{} @ {} Hz mode {}", head, c.speed_hz, c.mode);
          },
          [&](const I2cConfig& c) { return fmt::format("{} addr 0x{:02x}", head, c.address); },
          [&](const UartConfig& c) { return fmt::format("{} @ {} baud", head, c.baud); },
          [&](const CameraConfig& c) {
            return fmt::format("{} {}x{} GREY, {} buffers", head, c.width_px, c.height_px,
                               c.buffer_count);
          },
          [&](const auto&) { return head; }},
      entry.config);
}

Status BoardDescription::add(std::string device_name, DeviceConfig config) {
  if (device_name.empty()) {
    return make_error(Errc::kInvalidArgument, "board '{}': device without a name", name_);
  }
  if (find(device_name).ok()) {
    return make_error(Errc::kInvalidArgument, "board '{}': device '{}' defined twice", name_,
                      device_name);
  }
  DeviceEntry entry{std::move(device_name), std::move(config)};
  if (entry.path().empty()) {
    return make_error(Errc::kInvalidArgument, "board '{}': device '{}' has no path", name_,
                      entry.name);
  }
  const Status valid = std::visit([](const auto& c) { return check_config(c); }, entry.config);
  if (!valid.ok()) {
    return valid.error().with_context(fmt::format("board '{}': device '{}'", name_, entry.name));
  }
  devices_.push_back(std::move(entry));
  return Status::success();
}

Result<const DeviceEntry*> BoardDescription::find(std::string_view device_name) const {
  const auto it = std::find_if(devices_.begin(), devices_.end(),
                               [&](const DeviceEntry& d) { return d.name == device_name; });
  if (it != devices_.end())
    return &*it;
  std::string known;
  for (const DeviceEntry& d : devices_) {
    fmt::format_to(std::back_inserter(known), "{}{}", known.empty() ? "" : ", ", d.name);
  }
  return make_error(Errc::kNotFound, "board '{}': no device named '{}' (known: {})", name_,
                    device_name, known.empty() ? "none" : known);
}

template <typename Config>
Result<const Config*> BoardDescription::find_as(std::string_view device_name,
                                                DeviceKind wanted) const {
  auto entry = find(device_name);
  if (!entry.ok())
    return entry.error();
  const DeviceEntry& d = **entry;
  if (d.kind() != wanted) {
    return make_error(Errc::kInvalidArgument, "board '{}': device '{}' is {} ({}), not {}", name_,
                      d.name, device_kind_name(d.kind()), d.path(), device_kind_name(wanted));
  }
  return &std::get<Config>(d.config);
}

Result<const SpiConfig*> BoardDescription::spi(std::string_view device_name) const {
  return find_as<SpiConfig>(device_name, DeviceKind::kSpi);
}
Result<const I2cConfig*> BoardDescription::i2c(std::string_view device_name) const {
  return find_as<I2cConfig>(device_name, DeviceKind::kI2c);
}
Result<const UartConfig*> BoardDescription::uart(std::string_view device_name) const {
  return find_as<UartConfig>(device_name, DeviceKind::kUart);
}
Result<const CameraConfig*> BoardDescription::camera(std::string_view device_name) const {
  return find_as<CameraConfig>(device_name, DeviceKind::kCamera);
}
Result<const PpsConfig*> BoardDescription::pps(std::string_view device_name) const {
  return find_as<PpsConfig>(device_name, DeviceKind::kPps);
}
Result<const CanConfig*> BoardDescription::can(std::string_view device_name) const {
  return find_as<CanConfig>(device_name, DeviceKind::kCan);
}

BoardDescription gici_board() {
  BoardDescription board("gici");
  // The table is fixed and valid; each add() can only fail on a programming error,
  // which the board test catches.
  (void)board.add("imu_accel", SpiConfig{"/dev/spidev0.0", 10'000'000, 0, 8});
  (void)board.add("imu_gyro", SpiConfig{"/dev/spidev0.1", 10'000'000, 0, 8});
  (void)board.add("camera", CameraConfig{"/dev/video0", 752, 480, 4});
  (void)board.add("camera_i2c", I2cConfig{"/dev/i2c-1", 0x48});
  (void)board.add("gnss_uart", UartConfig{"/dev/ttyS1", 460'800});
  (void)board.add("export_uart", UartConfig{"/dev/ttyS2", 921'600});
  (void)board.add("nmea_uart", UartConfig{"/dev/ttyS3", 115'200});
  (void)board.add("pps", PpsConfig{"/dev/pps0"});
  (void)board.add("can", CanConfig{"can0"});
  return board;
}

}  // namespace gici::hal
