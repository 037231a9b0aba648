#include "tools/cli/progress.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>

namespace sb::cli {

Progress::Progress(std::string label, bool enabled)
    : label_(std::move(label)),
      enabled_(enabled),
      tty_(isatty(STDERR_FILENO) != 0),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_ - std::chrono::hours(1)),
      redraw_period_(tty_ ? std::chrono::milliseconds(100) : std::chrono::milliseconds(5000)) {}

bool Progress::due() const {
  return enabled_ && std::chrono::steady_clock::now() - last_draw_ >= redraw_period_;
}

void Progress::update(double fraction, const std::string& text) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - last_draw_ < redraw_period_) return;
  last_draw_ = now;
  const double elapsed_s = std::chrono::duration<double>(now - start_).count();
  const double eta_s = fraction > 1e-6 ? elapsed_s * (1.0 - fraction) / fraction : 0.0;
  constexpr int kWidth = 24;
  const int filled = static_cast<int>(std::lround(fraction * kWidth));
  std::string bar(static_cast<std::size_t>(filled), '#');
  bar.resize(kWidth, '.');
  std::fprintf(stderr, "%s%s [%s] %5.1f%% %s  eta %.0fs%s", tty_ ? "\r" : "", label_.c_str(),
               bar.c_str(), 100.0 * fraction, text.c_str(), eta_s, tty_ ? "\033[K" : "\n");
  std::fflush(stderr);
}

void Progress::finish(const std::string& text) {
  if (!enabled_) return;
  const double elapsed_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  std::fprintf(stderr, "%s%s done in %.1fs %s%s\n", tty_ ? "\r" : "", label_.c_str(), elapsed_s,
               text.c_str(), tty_ ? "\033[K" : "");
}

}  // namespace sb::cli
