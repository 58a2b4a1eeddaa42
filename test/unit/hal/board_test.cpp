#include "gici/hal/board.hpp"

#include <gtest/gtest.h>

#include <string>

namespace gici::hal {
namespace {

bool contains(std::string_view text, std::string_view part) {
  return text.find(part) != std::string_view::npos;
}

TEST(GiciBoard, HasTheWiringOfTheBoard) {
  const BoardDescription board = gici_board();
  ASSERT_EQ(board.devices().size(), 9u);

  auto accel = board.spi("imu_accel");
  ASSERT_TRUE(accel.ok()) << accel.error().message();
  EXPECT_EQ((*accel)->path, "/dev/spidev0.0");
  EXPECT_EQ((*accel)->speed_hz, 10'000'000u);
  EXPECT_EQ((*accel)->mode, 0);
  EXPECT_EQ((*accel)->bits_per_word, 8);
  auto gyro = board.spi("imu_gyro");
  ASSERT_TRUE(gyro.ok());
  EXPECT_EQ((*gyro)->path, "/dev/spidev0.1");

  auto camera = board.camera("camera");
  ASSERT_TRUE(camera.ok());
  EXPECT_EQ((*camera)->path, "/dev/video0");
  EXPECT_EQ((*camera)->width_px, 752u);
  EXPECT_EQ((*camera)->height_px, 480u);
  auto camera_i2c = board.i2c("camera_i2c");
  ASSERT_TRUE(camera_i2c.ok());
  EXPECT_EQ((*camera_i2c)->path, "/dev/i2c-1");
  EXPECT_EQ((*camera_i2c)->address, 0x48);

  auto uart = board.uart("gnss_uart");
  ASSERT_TRUE(uart.ok());
  EXPECT_EQ((*uart)->path, "/dev/ttyS1");
  EXPECT_EQ((*uart)->baud, 460'800u);
  auto record_uart = board.uart("export_uart");
  ASSERT_TRUE(record_uart.ok());
  EXPECT_EQ((*record_uart)->path, "/dev/ttyS2");
  EXPECT_EQ((*record_uart)->baud, 921'600u);
  auto nmea_uart = board.uart("nmea_uart");
  ASSERT_TRUE(nmea_uart.ok());
  EXPECT_EQ((*nmea_uart)->path, "/dev/ttyS3");
  EXPECT_EQ((*nmea_uart)->baud, 115'200u);

  auto pps = board.pps("pps");
  ASSERT_TRUE(pps.ok());
  EXPECT_EQ((*pps)->path, "/dev/pps0");
  auto can = board.can("can");
  ASSERT_TRUE(can.ok());
  EXPECT_EQ((*can)->interface_name, "can0");
}

TEST(GiciBoard, UnknownDeviceErrorNamesTheDeviceAndTheBoard) {
  const BoardDescription board = gici_board();
  auto missing = board.find("imu_acel");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().code(), Errc::kNotFound);
  EXPECT_TRUE(contains(missing.error().message(), "'imu_acel'")) << missing.error().message();
  EXPECT_TRUE(contains(missing.error().message(), "board 'gici'"));
  EXPECT_TRUE(contains(missing.error().message(), "imu_accel, imu_gyro"));
}

TEST(GiciBoard, WrongKindIsAnError) {
  const BoardDescription board = gici_board();
  auto wrong = board.spi("gnss_uart");
  ASSERT_FALSE(wrong.ok());
  EXPECT_EQ(wrong.error().code(), Errc::kInvalidArgument);
  EXPECT_EQ(wrong.error().message(),
            "board 'gici': device 'gnss_uart' is uart (/dev/ttyS1), not spi");
}

TEST(BoardDescription, DescribesEachKind) {
  const BoardDescription board = gici_board();
  EXPECT_EQ(describe(**board.find("imu_accel")),
            "imu_accel: spi /dev/spidev0.0 @ 10000000 Hz mode 0");
  EXPECT_EQ(describe(**board.find("camera_i2c")), "camera_i2c: i2c /dev/i2c-1 addr 0x48");
  EXPECT_EQ(describe(**board.find("gnss_uart")), "gnss_uart: uart /dev/ttyS1 @ 460800 baud");
  EXPECT_EQ(describe(**board.find("camera")), "camera: v4l2 /dev/video0 752x480 GREY, 4 buffers");
  EXPECT_EQ(describe(**board.find("can")), "can: can can0");
}

TEST(BoardDescription, RefusesDuplicatesAndImpossibleSettings) {
  BoardDescription board("test");
  EXPECT_TRUE(board.add("a", SpiConfig{"/dev/spidev1.0", 1'000'000, 3, 8}).ok());
  const Status twice = board.add("a", UartConfig{"/dev/ttyS0", 9600});
  ASSERT_FALSE(twice.ok());
  EXPECT_TRUE(contains(twice.error().message(), "defined twice"));

  const Status mode = board.add("b", SpiConfig{"/dev/spidev1.1", 1'000'000, 4, 8});
  ASSERT_FALSE(mode.ok());
  EXPECT_EQ(mode.error().message(), "board 'test': device 'b': spi mode 4 is not 0..3");
  EXPECT_FALSE(board.add("c", I2cConfig{"/dev/i2c-0", 0x80}).ok());
  EXPECT_FALSE(board.add("d", UartConfig{"/dev/ttyS0", 0}).ok());
  EXPECT_FALSE(board.add("e", CameraConfig{"/dev/video1", 752, 480, 1}).ok());
  EXPECT_FALSE(board.add("f", PpsConfig{""}).ok());
  EXPECT_FALSE(board.add("", CanConfig{"can1"}).ok());
  EXPECT_EQ(board.devices().size(), 1u);
}

}  // namespace
}  // namespace gici::hal
