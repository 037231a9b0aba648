#pragma once
// A one-line progress display on stderr for long work, redrawn in place on a terminal and
// printed as plain lines at most every few seconds otherwise (CI logs).
#include <chrono>
#include <string>

namespace sb::cli {

class Progress {
 public:
  explicit Progress(std::string label, bool enabled = true);
  // fraction in [0, 1]; text is appended after the bar.
  void update(double fraction, const std::string& text);
  // Whether update() would draw now. Callers that run every control cycle check it first, so
  // the status text is only formatted when it is shown.
  bool due() const;
  void finish(const std::string& text);

 private:
  std::string label_;
  bool enabled_;
  bool tty_;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_draw_;
  std::chrono::steady_clock::duration redraw_period_;
};

}  // namespace sb::cli
