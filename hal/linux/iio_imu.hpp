#pragma once
// hal::Imu on the Linux Industrial I/O (IIO) subsystem, read through sysfs in direct mode:
// value = (in_<type>_<axis>_raw + offset) * scale, accel in m/s², anglvel in rad/s (IIO ABI).
// Accelerometer and gyro may be one IIO device or two (the kernel's BMI088 and LSM6DSx drivers
// make two), found by the `name` attribute. Scales, offsets and the mount matrix (in_<type>_
// mount_matrix or mount_matrix, from the device tree: the sensor's axes to the board's) are read
// once at open().
//
// Why not libiio (Debian libiio-dev), the usual IIO library: its local backend has the paths
// /sys/bus/iio/devices and /dev/iio:deviceN compiled in (libiio 0.24 local.c), so it cannot be
// pointed at a fake device tree in a test, and this machine's kernel has no IIO device to read;
// the board images would also need it (and libxml2) in every sysroot. These are the same sysfs
// files libiio's local backend reads. Buffered reads from /dev/iio:deviceN (scan_elements,
// triggers) are not done yet: direct mode is one bus transaction per attribute, enough at 100 Hz.
// read() does blocking file I/O (the driver talks to the part): call it off the control step.
#include <array>
#include <cstdint>
#include <memory>

#include "hal/clock.hpp"
#include "hal/imu.hpp"
#include "hal/linux/open_error.hpp"

namespace sb::hal {

class IioImu;

struct IioImuOptions {
  const char* devices_dir = "/sys/bus/iio/devices";  // a test passes a fake tree
  const char* accel_name = nullptr;  // the accelerometer's `name`; null: the first device with one
  const char* gyro_name = nullptr;   // the gyro's `name`; null: the first device with one
};

struct IioImuOpenResult {
  std::unique_ptr<IioImu> imu;  // null when opening failed
  OpenError error;
};

class IioImu final : public Imu {
 public:
  // `clock` stamps the samples (direct mode reads carry no timestamp) and outlives the IMU.
  static IioImuOpenResult open(const IioImuOptions& options, const Clock& clock);

  ~IioImu() override;
  IioImu(const IioImu&) = delete;
  IioImu& operator=(const IioImu&) = delete;

  ImuSample read() const override;

  // The conversions applied to each axis, for the log line at start-up and the tests.
  struct Channel {
    int fd = -1;
    double scale = 0.0;
    double offset = 0.0;
  };
  using Matrix = std::array<std::array<double, 3>, 3>;  // row-major: board = m * sensor
  const std::array<Channel, 3>& accel_channels() const { return accel_; }
  const std::array<Channel, 3>& rate_channels() const { return rate_; }
  const Matrix& accel_mount() const { return accel_mount_; }
  const Matrix& rate_mount() const { return rate_mount_; }

 private:
  explicit IioImu(const Clock& clock) : clock_(&clock) {}

  const Clock* clock_;
  std::array<Channel, 3> accel_{};
  std::array<Channel, 3> rate_{};
  Matrix accel_mount_{};
  Matrix rate_mount_{};
};

// Parses one sysfs attribute's text ("123\n", "-0.000598\n"): false on anything else. Exposed for
// the tests.
bool parse_iio_integer(const char* text, long long& out);
bool parse_iio_number(const char* text, double& out);
// "x1, y1, z1; x2, y2, z2; x3, y3, z3" (the IIO core's format), rows of the matrix.
bool parse_iio_mount_matrix(const char* text, IioImu::Matrix& out);

}  // namespace sb::hal
