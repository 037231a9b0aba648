#include "hal/linux/open_error.hpp"

#include <cstdio>

namespace sb::hal {

void set_open_error(OpenError& error, int errno_value, const char* format, ...) {
  va_list args;
  va_start(args, format);
  set_open_error_v(error, errno_value, format, args);
  va_end(args);
}

void set_open_error_v(OpenError& error, int errno_value, const char* format, va_list args) {
  error.errno_value = errno_value;
  std::vsnprintf(error.text.data(), error.text.size(), format, args);
}

}  // namespace sb::hal
