#include "hal/linux/iio_imu.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>

namespace sb::hal {
namespace {

// Device numbers are tried in order rather than listed with readdir, so which device is taken
// does not depend on the directory's order. A board has a handful.
constexpr int kMaxIioDevices = 64;
constexpr std::size_t kPathBytes = 512;
constexpr std::size_t kAttrBytes = 64;
constexpr std::array<char, 3> kAxes{'x', 'y', 'z'};

bool is_space(char c) {
  return c == ' ' || c == '\n' || c == '\t' || c == '\r';
}

bool only_space(const char* p) {
  while (*p != '\0') {
    if (!is_space(*p)) return false;
    ++p;
  }
  return true;
}

// Reads a whole small attribute from offset 0 (sysfs produces it anew on every read from 0).
bool read_attr_fd(int fd, std::array<char, kAttrBytes>& out) {
  const ssize_t n = pread(fd, out.data(), out.size() - 1, 0);
  if (n <= 0) return false;
  out[static_cast<std::size_t>(n)] = '\0';
  return true;
}

bool read_attr_path(const char* path, std::array<char, kAttrBytes>& out) {
  const int fd = ::open(path, O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  const bool ok = read_attr_fd(fd, out);
  ::close(fd);
  return ok;
}

bool exists(const char* path) {
  struct stat st {};
  return ::stat(path, &st) == 0;
}

struct Path {
  std::array<char, kPathBytes> text{};
  const char* c_str() const { return text.data(); }
};

Path device_path(const char* dir, int n, const char* attr) {
  Path p;
  std::snprintf(p.text.data(), p.text.size(), "%s/iio:device%d/%s", dir, n, attr);
  return p;
}

// First device number that has in_<type>_x_raw and, if a name is asked for, that name.
int find_device(const char* dir, const char* type, const char* name) {
  std::array<char, 48> raw{};
  std::snprintf(raw.data(), raw.size(), "in_%s_x_raw", type);
  for (int n = 0; n < kMaxIioDevices; ++n) {
    if (!exists(device_path(dir, n, raw.data()).c_str())) continue;
    if (name == nullptr) return n;
    std::array<char, kAttrBytes> text{};
    if (!read_attr_path(device_path(dir, n, "name").c_str(), text)) continue;
    const std::size_t len = std::strlen(name);
    if (std::strncmp(text.data(), name, len) == 0 && only_space(text.data() + len)) return n;
  }
  return -1;
}

// The per-axis attribute if the driver has one, else the one the type's axes share; false when
// the driver has neither.
bool read_axis_attr(const char* dir, int n, const char* type, char axis, const char* what,
                    std::array<char, kAttrBytes>& text) {
  std::array<char, 48> attr{};
  std::snprintf(attr.data(), attr.size(), "in_%s_%c_%s", type, axis, what);
  if (read_attr_path(device_path(dir, n, attr.data()).c_str(), text)) return true;
  std::snprintf(attr.data(), attr.size(), "in_%s_%s", type, what);
  return read_attr_path(device_path(dir, n, attr.data()).c_str(), text);
}

constexpr IioImu::Matrix kIdentity{{{1.0, 0.0, 0.0}, {0.0, 1.0, 0.0}, {0.0, 0.0, 1.0}}};

// The type's own mount matrix, else the device's, else none (identity); a malformed one is an
// error, since taking it as identity would silently turn the axes.
bool read_mount_matrix(const char* dir, int n, const char* type, IioImu::Matrix& out,
                       OpenError& error) {
  std::array<char, 48> attr{};
  std::array<char, 128> text{};
  std::snprintf(attr.data(), attr.size(), "in_%s_mount_matrix", type);
  Path path = device_path(dir, n, attr.data());
  if (!exists(path.c_str())) path = device_path(dir, n, "mount_matrix");
  out = kIdentity;
  if (!exists(path.c_str())) return true;
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  const ssize_t got = fd >= 0 ? pread(fd, text.data(), text.size() - 1, 0) : -1;
  if (fd >= 0) ::close(fd);
  if (got <= 0) {
    set_open_error(error, EIO, "iio: %s: cannot read", path.c_str());
    return false;
  }
  text[static_cast<std::size_t>(got)] = '\0';
  if (!parse_iio_mount_matrix(text.data(), out)) {
    set_open_error(error, EINVAL, "iio: %s: not a mount matrix (\"x1, y1, z1; x2, y2, z2; ...\")",
                   path.c_str());
    return false;
  }
  return true;
}

bool open_channels(const char* dir, const char* type, const char* name, const char* label,
                   std::array<IioImu::Channel, 3>& channels, IioImu::Matrix& mount,
                   OpenError& error) {
  const int n = find_device(dir, type, name);
  if (n < 0) {
    set_open_error(error, ENODEV, "iio: no %s under %s (no iio:deviceN with in_%s_x_raw%s%s)",
                   label, dir, type, name != nullptr ? " named " : "", name != nullptr ? name : "");
    return false;
  }
  if (!read_mount_matrix(dir, n, type, mount, error)) return false;
  for (std::size_t a = 0; a < kAxes.size(); ++a) {
    IioImu::Channel& ch = channels[a];
    std::array<char, kAttrBytes> text{};
    if (!read_axis_attr(dir, n, type, kAxes[a], "scale", text) ||
        !parse_iio_number(text.data(), ch.scale) || !std::isfinite(ch.scale) || ch.scale == 0.0) {
      set_open_error(error, EINVAL, "iio: %s/iio:device%d: no usable in_%s_%c_scale or in_%s_scale",
                     dir, n, type, kAxes[a], type);
      return false;
    }
    // An offset is optional (most IMU drivers have none); a malformed one is an error.
    ch.offset = 0.0;
    if (read_axis_attr(dir, n, type, kAxes[a], "offset", text) &&
        (!parse_iio_number(text.data(), ch.offset) || !std::isfinite(ch.offset))) {
      set_open_error(error, EINVAL,
                     "iio: %s/iio:device%d: malformed in_%s_%c_offset or in_%s_offset", dir, n,
                     type, kAxes[a], type);
      return false;
    }
    std::array<char, 48> attr{};
    std::snprintf(attr.data(), attr.size(), "in_%s_%c_raw", type, kAxes[a]);
    const Path raw = device_path(dir, n, attr.data());
    ch.fd = ::open(raw.c_str(), O_RDONLY | O_CLOEXEC);
    if (ch.fd < 0) {
      const int e = errno;
      set_open_error(error, e, "iio: %s: %s", raw.c_str(), std::strerror(e));
      return false;
    }
  }
  return true;
}

bool read_channel(const IioImu::Channel& ch, double& out) {
  std::array<char, kAttrBytes> text{};
  long long raw = 0;
  if (!read_attr_fd(ch.fd, text) || !parse_iio_integer(text.data(), raw)) return false;
  out = (static_cast<double>(raw) + ch.offset) * ch.scale;
  return true;
}

// The three axes of one sensor, through its mount matrix; false if any axis failed.
bool read_vector(const std::array<IioImu::Channel, 3>& channels, const IioImu::Matrix& mount,
                 std::array<float, 3>& out) {
  std::array<double, 3> v{};
  bool ok = true;
  for (std::size_t a = 0; a < 3; ++a) ok = read_channel(channels[a], v[a]) && ok;
  for (std::size_t r = 0; r < 3; ++r) {
    const double board = mount[r][0] * v[0] + mount[r][1] * v[1] + mount[r][2] * v[2];
    out[r] = static_cast<float>(board);
    ok = ok && std::isfinite(out[r]);
  }
  return ok;
}

}  // namespace

bool parse_iio_integer(const char* text, long long& out) {
  char* end = nullptr;
  errno = 0;
  const long long v = std::strtoll(text, &end, 10);
  if (end == text || errno != 0 || !only_space(end)) return false;
  out = v;
  return true;
}

bool parse_iio_mount_matrix(const char* text, IioImu::Matrix& out) {
  const char* p = text;
  IioImu::Matrix m{};
  for (std::size_t i = 0; i < 9; ++i) {
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(p, &end);
    if (end == p || errno != 0 || !std::isfinite(v)) return false;
    m[i / 3][i % 3] = v;
    p = end;
    while (*p == ' ') ++p;
    const char sep = i == 8 ? '\0' : (i % 3 == 2 ? ';' : ',');
    if (sep != '\0') {
      if (*p != sep) return false;
      ++p;
    }
  }
  if (!only_space(p)) return false;
  out = m;
  return true;
}

bool parse_iio_number(const char* text, double& out) {
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(text, &end);
  if (end == text || errno != 0 || !only_space(end)) return false;
  out = v;
  return true;
}

IioImuOpenResult IioImu::open(const IioImuOptions& options, const Clock& clock) {
  IioImuOpenResult result;
  std::unique_ptr<IioImu> imu(new IioImu(clock));
  if (!open_channels(options.devices_dir, "accel", options.accel_name, "accelerometer", imu->accel_,
                     imu->accel_mount_, result.error) ||
      !open_channels(options.devices_dir, "anglvel", options.gyro_name, "gyro", imu->rate_,
                     imu->rate_mount_, result.error)) {
    return result;
  }
  result.imu = std::move(imu);
  return result;
}

IioImu::~IioImu() {
  for (auto* channels : {&accel_, &rate_}) {
    for (Channel& ch : *channels) {
      if (ch.fd >= 0) ::close(ch.fd);
    }
  }
}

ImuSample IioImu::read() const {
  ImuSample s;
  s.stamp_us = clock_->now_us();
  const bool accel_ok = read_vector(accel_, accel_mount_, s.accel_mps2);
  const bool ok = read_vector(rate_, rate_mount_, s.rate_radps) && accel_ok;
  if (!ok) {
    s.accel_mps2 = {};
    s.rate_radps = {};
  }
  s.valid = ok;
  return s;
}

}  // namespace sb::hal
