#include "firmware/app/config_file.hpp"

#include <cctype>
#include <cerrno>
#include <cinttypes>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <type_traits>

#include "firmware/app/config_fields.hpp"

namespace sb::fw::app {
namespace {

constexpr std::size_t kMaxKey = 64;
constexpr std::size_t kMaxLine = 256;
constexpr std::size_t kMaxFields = 64;

// Walks firmware_config_fields with the full dotted key, handing each field to leaf.
template <class Leaf>
class KeyWalker {
 public:
  explicit KeyWalker(Leaf& leaf) : leaf_(leaf) {}

  template <class T, class Fields>
  void group(const char* name, T& member, Fields&& fields) {
    const std::size_t saved = push(name, ".");
    fields(*this, member);
    pop(saved);
  }
  template <class T, class B>
  void field(const char* name, T& member, B lo, B hi) {
    const std::size_t saved = push(name, "");
    leaf_(key_, index_++, member, lo, hi);
    pop(saved);
  }
  template <class T>
  void field(const char* name, T& member) {
    const std::size_t saved = push(name, "");
    leaf_(key_, index_++, member);
    pop(saved);
  }

 private:
  std::size_t push(const char* name, const char* suffix) {
    const std::size_t saved = length_;
    const int n = std::snprintf(key_ + length_, sizeof key_ - length_, "%s%s", name, suffix);
    if (n > 0) length_ = std::min(sizeof key_ - 1, length_ + static_cast<std::size_t>(n));
    return saved;
  }
  void pop(std::size_t saved) {
    length_ = saved;
    key_[length_] = '\0';
  }

  Leaf& leaf_;
  char key_[kMaxKey] = {};
  std::size_t length_ = 0;
  std::size_t index_ = 0;
};

template <class Leaf, class C>
void walk(Leaf& leaf, C& config) {
  KeyWalker<Leaf> w(leaf);
  firmware_config_fields(w, config);
}

bool parse_value(const char* s, float& out) {
  errno = 0;
  char* end = nullptr;
  const float v = std::strtof(s, &end);
  if (end == s || *end != '\0' || errno != 0 || !std::isfinite(v)) return false;
  out = v;
  return true;
}
bool parse_value(const char* s, std::uint32_t& out) {
  if (!std::isdigit(static_cast<unsigned char>(*s))) return false;  // no sign, no blank
  errno = 0;
  char* end = nullptr;
  const unsigned long long v = std::strtoull(s, &end, 10);
  if (*end != '\0' || errno != 0 || v > UINT32_MAX) return false;
  out = static_cast<std::uint32_t>(v);
  return true;
}
bool parse_value(const char* s, int& out) {
  errno = 0;
  char* end = nullptr;
  const long long v = std::strtoll(s, &end, 10);  // long is 32 bits on armhf
  if (end == s || *end != '\0' || errno != 0 || v < INT32_MIN || v > INT32_MAX) return false;
  out = static_cast<int>(v);
  return true;
}
bool parse_value(const char* s, bool& out) {
  if (std::strcmp(s, "true") == 0) {
    out = true;
  } else if (std::strcmp(s, "false") == 0) {
    out = false;
  } else {
    return false;
  }
  return true;
}

const char* kind_of(float) {
  return "a number";
}
const char* kind_of(std::uint32_t) {
  return "a whole number >= 0";
}
const char* kind_of(int) {
  return "a whole number";
}

// The shortest form that reads back to the same float (0.9, not 0.899999976); 9 digits always do.
void format(char* out, std::size_t n, float v) {
  for (int digits = 6; digits <= 9; ++digits) {
    std::snprintf(out, n, "%.*g", digits, static_cast<double>(v));
    if (std::strtof(out, nullptr) == v) return;
  }
}
void format(char* out, std::size_t n, std::uint32_t v) {
  std::snprintf(out, n, "%" PRIu32, v);
}
void format(char* out, std::size_t n, int v) {
  std::snprintf(out, n, "%d", v);
}
void format(char* out, std::size_t n, bool v) {
  std::snprintf(out, n, "%s", v ? "true" : "false");
}

// "key = v is out of range lo..hi" into why, or nothing when v is in range.
template <class T>
bool in_range(const char* key, T v, T lo, T hi, char* why, std::size_t n) {
  if (v >= lo && v <= hi) return true;
  char a[32], b[32], c[32];
  format(a, sizeof a, v);
  format(b, sizeof b, lo);
  format(c, sizeof c, hi);
  std::snprintf(why, n, "%s = %s is out of range %s..%s", key, a, b, c);
  return false;
}

// Sets the field named key from text, unless seen says a line before set it.
struct Setter {
  const char* key = nullptr;
  const char* text = nullptr;
  const bool* seen = nullptr;
  bool found = false;
  bool twice = false;
  std::size_t index = 0;
  char why[kMaxLine + 64] = {};

  bool take(const char* full, std::size_t i) {
    if (std::strcmp(full, key) != 0) return false;
    found = true;
    index = i;
    twice = i < kMaxFields && seen[i];
    return !twice;
  }

  template <class T, class B>
  void operator()(const char* full, std::size_t i, T& member, B lo, B hi) {
    if (!take(full, i)) return;
    T v{};
    if (!parse_value(text, v)) {
      std::snprintf(why, sizeof why, "%s = '%s' is not %s", key, text, kind_of(v));
    } else if (in_range(key, v, static_cast<T>(lo), static_cast<T>(hi), why, sizeof why)) {
      member = v;
    }
  }
  void operator()(const char* full, std::size_t i, bool& member) {
    if (!take(full, i)) return;
    if (!parse_value(text, member)) {
      std::snprintf(why, sizeof why, "%s = '%s' is not true or false", key, text);
    }
  }
};

struct RangeChecker {
  const char* source = nullptr;
  std::FILE* log = nullptr;
  int bad = 0;
  template <class T, class B>
  void operator()(const char* key, std::size_t, const T& v, B lo, B hi) {
    char why[kMaxLine];  // a key of the table and three numbers of at most 31 characters
    if (!in_range<T>(key, v, static_cast<T>(lo), static_cast<T>(hi), why, sizeof why)) {
      std::fprintf(log, "strut-fw: %s: %s\n", source, why);
      ++bad;
    }
  }
  void operator()(const char*, std::size_t, const bool&) {}
};

struct Printer {
  std::FILE* out = nullptr;
  template <class T, class... B>
  void operator()(const char* key, std::size_t, const T& v, B...) {
    char text[32];
    format(text, sizeof text, v);
    std::fprintf(out, "%s = %s\n", key, text);
  }
};

struct Counter {
  std::size_t fields = 0;
  template <class T, class... B>
  void operator()(const char*, std::size_t, const T&, B...) {
    ++fields;
  }
};

char* trim(char* s) {
  while (std::isspace(static_cast<unsigned char>(*s))) ++s;
  char* end = s + std::strlen(s);
  while (end > s && std::isspace(static_cast<unsigned char>(end[-1]))) --end;
  *end = '\0';
  return s;
}

}  // namespace

int check_config(const FirmwareConfig& c, const char* source, std::FILE* log) {
  RangeChecker ranges{source, log};
  walk(ranges, c);
  int bad = ranges.bad;
  const auto fail = [&](const char* fmt, auto... args) {
    std::fprintf(log, "strut-fw: %s: ", source);
    std::fprintf(log, fmt, args...);
    std::fputc('\n', log);
    ++bad;
  };
  char lo[32], hi[32], v[32];
  format(lo, sizeof lo, c.rest_length.min_m);
  format(hi, sizeof hi, c.rest_length.max_m);
  if (!(c.rest_length.min_m < c.rest_length.max_m)) {
    fail("rest_length.min_m = %s must be below rest_length.max_m = %s", lo, hi);
  }
  const float neutral_m = c.recovery.neutral_rest_length_m;
  format(v, sizeof v, neutral_m);
  if (neutral_m < c.rest_length.min_m || neutral_m > c.rest_length.max_m) {
    fail("recovery.neutral_rest_length_m = %s must lie in rest_length %s..%s", v, lo, hi);
  }
  // Status, feedback and sensor frames come once a cycle, the goal slower: a bound of one cycle
  // or less would call every frame stale.
  const struct {
    const char* key;
    std::uint32_t value_us;
  } per_cycle[] = {{"status_timeout_us", c.status_timeout_us},
                   {"goal_timeout_us", c.goal_timeout_us},
                   {"feedback_timeout_us", c.feedback_timeout_us},
                   {"sensor_timeout_us", c.sensor_timeout_us},
                   {"recovery.settled_window_us", c.recovery.settled_window_us}};
  for (const auto& t : per_cycle) {
    if (t.value_us <= c.cycle_period_us) {
      fail("%s = %" PRIu32 " must be longer than cycle_period_us = %" PRIu32, t.key, t.value_us,
           c.cycle_period_us);
    }
  }
  // Bounds that must outlast, or not fall below, another field: the hard flop timeout its soft
  // one; the board's watch on a drive's heartbeat the drive's period (or every drive is lost
  // between two heartbeats), and the drives' watch on the board (0x1016:1) the board's period;
  // the bring-up back-off's ceiling its first wait.
  const struct {
    const char* key;
    std::uint32_t value;
    const char* other_key;
    std::uint32_t other;
    bool strictly_longer;
  } ordered[] = {
      {"recovery.flop_hard_timeout_us", c.recovery.flop_hard_timeout_us, "recovery.flop_timeout_us",
       c.recovery.flop_timeout_us, false},
      {"drive.heartbeat_consumer_timeout_ms", c.drive.heartbeat_consumer_timeout_ms,
       "drive.heartbeat_producer_ms", c.drive.heartbeat_producer_ms, true},
      {"drive.bringup_retry_max_us", c.drive.bringup_retry_max_us, "drive.bringup_retry_us",
       c.drive.bringup_retry_us, false},
      {"drive.master_heartbeat_timeout_ms", c.drive.master_heartbeat_timeout_ms,
       "drive.master_heartbeat_ms", c.drive.master_heartbeat_ms, true},
  };
  for (const auto& o : ordered) {
    if (o.strictly_longer ? o.value <= o.other : o.value < o.other) {
      fail("%s = %" PRIu32 " must %s %s = %" PRIu32, o.key, o.value,
           o.strictly_longer ? "be longer than" : "not be below", o.other_key, o.other);
    }
  }
  return bad;
}

int read_config_file(const char* path, FirmwareConfig& config, std::FILE* log) {
  std::FILE* f = std::fopen(path, "r");
  if (f == nullptr) {
    std::fprintf(log, "strut-fw: cannot read config %s: %s\n", path, std::strerror(errno));
    return 1;
  }
  Counter counter;
  walk(counter, config);
  if (counter.fields > kMaxFields) {  // a programming error: raise kMaxFields
    std::fprintf(log, "strut-fw: config has more fields than the reader tracks (%zu)\n",
                 kMaxFields);
    std::fclose(f);
    return 1;
  }
  bool seen[kMaxFields] = {};
  int bad = 0;
  char line[kMaxLine];
  for (int number = 1; std::fgets(line, sizeof line, f) != nullptr; ++number) {
    const auto complain = [&](const char* why) {
      std::fprintf(log, "strut-fw: %s:%d: %s\n", path, number, why);
      ++bad;
    };
    if (std::strchr(line, '\n') == nullptr && !std::feof(f)) {
      complain("line longer than 255 characters");
      for (int ch = 0; ch != '\n' && ch != EOF;) ch = std::fgetc(f);
      continue;
    }
    char* text = trim(line);
    if (*text == '\0' || *text == '#') continue;
    char* eq = std::strchr(text, '=');
    if (eq == nullptr) {
      char why[kMaxLine + 32];
      std::snprintf(why, sizeof why, "'%s' is not 'key = value'", text);
      complain(why);
      continue;
    }
    *eq = '\0';
    Setter set{trim(text), trim(eq + 1), seen};
    walk(set, config);
    if (!set.found) {
      char why[kMaxLine + 32];
      std::snprintf(why, sizeof why, "unknown key '%s'", set.key);
      complain(why);
    } else if (set.twice) {
      char why[kMaxLine + 32];
      std::snprintf(why, sizeof why, "%s given twice", set.key);
      complain(why);
    } else if (set.why[0] != '\0') {
      complain(set.why);
    }
    if (set.found && set.index < kMaxFields) seen[set.index] = true;
  }
  std::fclose(f);
  return bad + check_config(config, path, log);
}

void write_config(const FirmwareConfig& config, std::FILE* out) {
  std::fputs("# strut-fw configuration (firmware/config.hpp); every key is optional\n", out);
  Printer p{out};
  walk(p, config);
}

}  // namespace sb::fw::app
