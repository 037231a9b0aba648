#pragma once
// Why opening a Linux backend failed, as text a person can act on. A fixed buffer rather than a
// std::string so that reporting a failure never allocates.
#include <array>
#include <cstdarg>
#include <cstddef>

namespace sb::hal {

struct OpenError {
  int errno_value = 0;           // the errno behind the failure, 0 when there was none
  std::array<char, 320> text{};  // NUL-terminated; empty when opening succeeded
  const char* message() const { return text.data(); }
  bool failed() const { return text[0] != '\0'; }
};

// Formats into error.text (truncating if it must) and records errno_value.
void set_open_error(OpenError& error, int errno_value, const char* format, ...)
    __attribute__((format(printf, 3, 4)));
void set_open_error_v(OpenError& error, int errno_value, const char* format, va_list args)
    __attribute__((format(printf, 3, 0)));

}  // namespace sb::hal
