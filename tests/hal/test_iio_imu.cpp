// hal::IioImu against fake IIO device trees laid out like /sys/bus/iio/devices (the attribute
// names of the kernel's IIO ABI, Documentation/ABI/testing/sysfs-bus-iio).
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "hal/linux/iio_imu.hpp"
#include "tests/hal/temp_dir.hpp"

namespace sb::hal {
namespace {

class FakeClock final : public Clock {
 public:
  std::uint64_t now_us() const override { return now; }
  std::uint64_t now = 1'000'000;
};

class FakeIioTree {
 public:
  // Rewrites in place (same inode), as sysfs shows a new value through the same open file.
  void write(int device, const std::string& attr, const std::string& text) const {
    const auto dir = root.path() / ("iio:device" + std::to_string(device));
    std::filesystem::create_directories(dir);
    std::ofstream(dir / attr, std::ios::trunc) << text;
  }
  void remove(int device, const std::string& attr) const {
    std::filesystem::remove(root.path() / ("iio:device" + std::to_string(device)) / attr);
  }
  // An accelerometer and a gyro with shared scales, as most drivers expose them.
  void add_imu(int device, const std::string& name, bool accel, bool gyro) const {
    write(device, "name", name + "\n");
    for (const char* axis : {"x", "y", "z"}) {
      if (accel) write(device, std::string("in_accel_") + axis + "_raw", "0\n");
      if (gyro) write(device, std::string("in_anglvel_") + axis + "_raw", "0\n");
    }
    // BMI088 accel at +-3 g (16 bit): 3*9.80665/32768 m/s² per LSB; gyro at +-2000 dps.
    if (accel) write(device, "in_accel_scale", "0.000897827\n");
    if (gyro) write(device, "in_anglvel_scale", "0.001065264\n");
  }
  std::string dir() const { return root.path().string(); }

  test::TempDir root;
};

TEST(IioImu, ReadsScaledAccelerationAndRateFromOneDevice) {
  FakeIioTree tree;
  tree.add_imu(0, "lsm6dso", true, true);
  tree.write(0, "in_accel_x_raw", "100\n");
  tree.write(0, "in_accel_y_raw", "-200\n");
  tree.write(0, "in_accel_z_raw", "10923\n");
  tree.write(0, "in_anglvel_x_raw", "1\n");
  tree.write(0, "in_anglvel_y_raw", "0\n");
  tree.write(0, "in_anglvel_z_raw", "-939\n");
  FakeClock clock;
  const std::string dir = tree.dir();
  auto opened = IioImu::open({.devices_dir = dir.c_str()}, clock);
  ASSERT_TRUE(opened.imu) << opened.error.message();
  const ImuSample s = opened.imu->read();
  EXPECT_TRUE(s.valid);
  EXPECT_EQ(s.stamp_us, clock.now);
  EXPECT_NEAR(s.accel_mps2[0], 100 * 0.000897827, 1e-6);
  EXPECT_NEAR(s.accel_mps2[1], -200 * 0.000897827, 1e-6);
  EXPECT_NEAR(s.accel_mps2[2], 9.80665, 1e-3);
  EXPECT_NEAR(s.rate_radps[0], 0.001065264, 1e-9);
  EXPECT_NEAR(s.rate_radps[2], -1.0003, 1e-3);
}

TEST(IioImu, SeesEachNewValueThroughTheFilesItKeepsOpen) {
  FakeIioTree tree;
  tree.add_imu(0, "imu", true, true);
  FakeClock clock;
  const std::string dir = tree.dir();
  auto opened = IioImu::open({.devices_dir = dir.c_str()}, clock);
  ASSERT_TRUE(opened.imu) << opened.error.message();
  EXPECT_EQ(opened.imu->read().accel_mps2[1], 0.0f);
  tree.write(0, "in_accel_y_raw", "1000\n");
  clock.now += 10'000;
  const ImuSample s = opened.imu->read();
  EXPECT_NEAR(s.accel_mps2[1], 0.897827, 1e-5);
  EXPECT_EQ(s.stamp_us, 1'010'000u);
}

TEST(IioImu, FindsAccelerometerAndGyroAsTwoDevicesByName) {
  // The kernel's BMI088 support: bmi088-accel is one IIO device, the gyro (bmg160) another. A
  // third, unrelated accelerometer comes first and must not be taken.
  FakeIioTree tree;
  tree.add_imu(0, "adxl345", true, false);
  tree.add_imu(1, "bmg160", false, true);
  tree.add_imu(2, "bmi088a", true, false);
  tree.write(0, "in_accel_x_raw", "5\n");
  tree.write(2, "in_accel_x_raw", "7\n");
  // Per-axis scale and an offset, which the ABI allows: (raw + offset) * scale.
  tree.write(1, "in_anglvel_z_scale", "0.5\n");
  tree.write(1, "in_anglvel_offset", "2\n");
  tree.write(1, "in_anglvel_z_raw", "4\n");
  FakeClock clock;
  const std::string dir = tree.dir();
  auto opened = IioImu::open(
      {.devices_dir = dir.c_str(), .accel_name = "bmi088a", .gyro_name = "bmg160"}, clock);
  ASSERT_TRUE(opened.imu) << opened.error.message();
  const ImuSample s = opened.imu->read();
  ASSERT_TRUE(s.valid);
  EXPECT_NEAR(s.accel_mps2[0], 7 * 0.000897827, 1e-7);
  EXPECT_NEAR(s.rate_radps[2], (4 + 2) * 0.5, 1e-6);
  EXPECT_NEAR(s.rate_radps[0], 2 * 0.001065264, 1e-9);  // shared scale, shared offset
}

TEST(IioImu, TurnsEachSensorsAxesThroughItsMountMatrix) {
  // The accelerometer is mounted turned 90 degrees about z (its own matrix); the gyro's device
  // has only the device-wide one, upside down about x.
  FakeIioTree tree;
  tree.add_imu(0, "imu", true, true);
  tree.write(0, "in_accel_scale", "1\n");
  tree.write(0, "in_anglvel_scale", "1\n");
  tree.write(0, "in_accel_mount_matrix", "0, -1, 0; 1, 0, 0; 0, 0, 1\n");
  tree.write(0, "mount_matrix", "1, 0, 0; 0, -1, 0; 0, 0, -1\n");
  tree.write(0, "in_accel_x_raw", "3\n");
  tree.write(0, "in_accel_y_raw", "5\n");
  tree.write(0, "in_accel_z_raw", "7\n");
  tree.write(0, "in_anglvel_x_raw", "2\n");
  tree.write(0, "in_anglvel_y_raw", "4\n");
  tree.write(0, "in_anglvel_z_raw", "6\n");
  FakeClock clock;
  const std::string dir = tree.dir();
  auto opened = IioImu::open({.devices_dir = dir.c_str()}, clock);
  ASSERT_TRUE(opened.imu) << opened.error.message();
  const ImuSample s = opened.imu->read();
  ASSERT_TRUE(s.valid);
  EXPECT_EQ(s.accel_mps2, (std::array<float, 3>{-5.0f, 3.0f, 7.0f}));
  EXPECT_EQ(s.rate_radps, (std::array<float, 3>{2.0f, -4.0f, -6.0f}));

  tree.write(0, "mount_matrix", "1, 0, 0; 0, 1, 0\n");
  auto bad = IioImu::open({.devices_dir = dir.c_str()}, clock);
  EXPECT_FALSE(bad.imu) << "a malformed matrix is an error, not the identity";
  EXPECT_NE(std::string(bad.error.message()).find("mount_matrix"), std::string::npos);
}

TEST(IioImu, NamesWhatIsMissingWhenItCannotOpen) {
  FakeIioTree tree;
  FakeClock clock;
  const std::string dir = tree.dir();
  auto none = IioImu::open({.devices_dir = dir.c_str()}, clock);
  EXPECT_FALSE(none.imu);
  EXPECT_NE(std::string(none.error.message()).find("no accelerometer"), std::string::npos)
      << none.error.message();

  tree.add_imu(0, "accel_only", true, false);
  auto no_gyro = IioImu::open({.devices_dir = dir.c_str()}, clock);
  EXPECT_FALSE(no_gyro.imu);
  EXPECT_NE(std::string(no_gyro.error.message()).find("no gyro"), std::string::npos);

  tree.add_imu(1, "gyro", false, true);
  auto wrong_name = IioImu::open({.devices_dir = dir.c_str(), .accel_name = "accel"}, clock);
  EXPECT_FALSE(wrong_name.imu) << "a name is matched whole, not as a prefix";
  EXPECT_NE(std::string(wrong_name.error.message()).find("named accel"), std::string::npos);

  tree.remove(1, "in_anglvel_scale");
  auto no_scale = IioImu::open({.devices_dir = dir.c_str()}, clock);
  EXPECT_FALSE(no_scale.imu);
  EXPECT_NE(std::string(no_scale.error.message()).find("in_anglvel_x_scale"), std::string::npos)
      << no_scale.error.message();

  tree.write(1, "in_anglvel_scale", "fast\n");
  EXPECT_FALSE(IioImu::open({.devices_dir = dir.c_str()}, clock).imu);
  tree.write(1, "in_anglvel_scale", "0\n");
  EXPECT_FALSE(IioImu::open({.devices_dir = dir.c_str()}, clock).imu) << "a zero scale";
  tree.write(1, "in_anglvel_scale", "0.001\n");
  tree.write(1, "in_anglvel_offset", "a lot\n");
  EXPECT_FALSE(IioImu::open({.devices_dir = dir.c_str()}, clock).imu) << "a malformed offset";
  tree.remove(1, "in_anglvel_offset");
  EXPECT_TRUE(IioImu::open({.devices_dir = dir.c_str()}, clock).imu);
}

TEST(IioImu, AReadingThatDoesNotParseIsInvalidAndCarriesNoValues) {
  FakeIioTree tree;
  tree.add_imu(0, "imu", true, true);
  tree.write(0, "in_accel_x_raw", "12\n");
  FakeClock clock;
  const std::string dir = tree.dir();
  auto opened = IioImu::open({.devices_dir = dir.c_str()}, clock);
  ASSERT_TRUE(opened.imu);
  tree.write(0, "in_anglvel_y_raw", "12 34\n");
  ImuSample s = opened.imu->read();
  EXPECT_FALSE(s.valid);
  EXPECT_EQ(s.accel_mps2[0], 0.0f);
  tree.write(0, "in_anglvel_y_raw", "");
  EXPECT_FALSE(opened.imu->read().valid) << "an empty read (the driver did not answer)";
  tree.write(0, "in_anglvel_y_raw", "-3\n");
  s = opened.imu->read();
  EXPECT_TRUE(s.valid);
  EXPECT_NEAR(s.accel_mps2[0], 12 * 0.000897827, 1e-7);
}

TEST(IioImu, ParsesSysfsNumbersStrictly) {
  long long i = 0;
  EXPECT_TRUE(parse_iio_integer("-32768\n", i));
  EXPECT_EQ(i, -32768);
  EXPECT_FALSE(parse_iio_integer("", i));
  EXPECT_FALSE(parse_iio_integer("1.5\n", i));
  EXPECT_FALSE(parse_iio_integer("99999999999999999999999\n", i));
  double d = 0;
  EXPECT_TRUE(parse_iio_number("0.000598550\n", d));
  EXPECT_DOUBLE_EQ(d, 0.000598550);
  EXPECT_FALSE(parse_iio_number("nope", d));
  EXPECT_FALSE(parse_iio_number("1 2", d));
  IioImu::Matrix m{};
  EXPECT_TRUE(parse_iio_mount_matrix("0.5, 0, 0; 0, 1, 0; 0, 0, -1\n", m));
  EXPECT_EQ(m[0][0], 0.5);
  EXPECT_EQ(m[2][2], -1.0);
  EXPECT_TRUE(parse_iio_mount_matrix("1,0,0;0,1,0;0,0,1", m));
  EXPECT_FALSE(parse_iio_mount_matrix("1, 0, 0; 0, 1, 0; 0, 0", m));
  EXPECT_FALSE(parse_iio_mount_matrix("1, 0, 0, 0, 1, 0, 0, 0, 1", m));
  EXPECT_FALSE(parse_iio_mount_matrix("1, 0, 0; 0, 1, 0; 0, 0, 1; 1", m));
  EXPECT_FALSE(parse_iio_mount_matrix("a, 0, 0; 0, 1, 0; 0, 0, 1", m));
}

}  // namespace
}  // namespace sb::hal
