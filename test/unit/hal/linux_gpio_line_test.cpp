// The GPIO character-device interrupt line as far as this machine allows: it
// has no /dev/gpiochip node, so the tests check the errors for a missing chip
// and for a node that is not a GPIO chip.
#include <gtest/gtest.h>

#include <string>

#include "gici/hal/linux/gpio_line.hpp"

namespace gici::hal_linux {
namespace {

TEST(GpioInterruptLine, GivenAMissingChipThenOpenFailsNamingTheDeviceAndPath) {
  auto line = GpioInterruptLine::open("imu_gyro_int3", "/dev/gpiochip-missing", 17,
                                      GpioInterruptLine::Edge::kRising);
  ASSERT_FALSE(line.ok());
  EXPECT_EQ(line.error().code(), Errc::kNotFound);
  EXPECT_EQ(line.error().message(),
            "imu_gyro_int3 (/dev/gpiochip-missing): open failed: No such file or directory");
}

TEST(GpioInterruptLine, GivenANodeThatIsNoGpioChipThenTheLineRequestFails) {
  auto line =
      GpioInterruptLine::open("imu_accel_int1", "/dev/null", 4, GpioInterruptLine::Edge::kFalling);
  ASSERT_FALSE(line.ok());
  EXPECT_EQ(line.error().message(),
            "imu_accel_int1 (/dev/null): GPIO_V2_GET_LINE_IOCTL failed: Inappropriate ioctl for "
            "device");
}

}  // namespace
}  // namespace gici::hal_linux
