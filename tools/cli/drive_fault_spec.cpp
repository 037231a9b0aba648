#include "tools/cli/drive_fault_spec.hpp"

#include <cstdlib>
#include <stdexcept>

#include "firmware/drives/cia402/drive_bus_map.hpp"
#include "firmware/topology/geometry.hpp"

namespace sb::cli {
namespace {

using Kind = sim::hil::DriveFaultSpec::Kind;

// CiA 301 emergency error codes: 0x2310 continuous over-current, 0x4210 excess temperature.
constexpr std::uint16_t kDefaultFaultCode = 0x2310;
constexpr std::uint16_t kDefaultEmcyCode = 0x4210;

bool parse_number(const std::string& s, double& out) {
  if (s.empty()) return false;
  char* end = nullptr;
  out = std::strtod(s.c_str(), &end);
  return *end == '\0' && out >= 0.0;
}

bool parse_u16(const std::string& s, std::uint16_t& out) {
  if (s.empty()) return false;
  char* end = nullptr;
  const unsigned long v = std::strtoul(s.c_str(), &end, 0);
  if (*end != '\0' || v > 0xFFFF) return false;
  out = static_cast<std::uint16_t>(v);
  return true;
}

}  // namespace

sim::hil::DriveFaultSpec parse_drive_fault_spec(const std::string& text) {
  const std::runtime_error bad(
      "--drive-fault '" + text +
      "' is not STRUT:DRIVE:KIND (STRUT 0-5, DRIVE 0-3; KIND fault[=CODE]@T, "
      "heartbeat@T[-T2], emcy[=CODE]@T[-T2], sdo-abort=OBJECT, "
      "boot-fault[=CODE])");
  sim::hil::DriveFaultSpec f;
  const std::size_t c1 = text.find(':');
  const std::size_t c2 = c1 == std::string::npos ? c1 : text.find(':', c1 + 1);
  if (c2 == std::string::npos) throw bad;
  double strut = -1;
  double drive = -1;
  if (!parse_number(text.substr(0, c1), strut) ||
      !parse_number(text.substr(c1 + 1, c2 - c1 - 1), drive) || strut != static_cast<int>(strut) ||
      drive != static_cast<int>(drive) || strut >= topo::kRods ||
      drive >= fw::cia402::kDrivesPerBus) {
    throw bad;
  }
  f.strut = static_cast<int>(strut);
  f.drive = static_cast<int>(drive);
  std::string kind = text.substr(c2 + 1);
  std::string when;
  if (const std::size_t at = kind.find('@'); at != std::string::npos) {
    when = kind.substr(at + 1);
    kind = kind.substr(0, at);
  }
  std::string value;
  if (const std::size_t eq = kind.find('='); eq != std::string::npos) {
    value = kind.substr(eq + 1);
    kind = kind.substr(0, eq);
    if (value.empty()) throw bad;
  }
  const bool timed = kind == "fault" || kind == "heartbeat" || kind == "emcy";
  if (timed == when.empty()) throw bad;
  if (kind == "fault" || kind == "emcy" || kind == "boot-fault") {
    f.kind = kind == "fault" ? Kind::kFault : kind == "emcy" ? Kind::kEmcy : Kind::kBootFault;
    f.code = kind == "emcy" ? kDefaultEmcyCode : kDefaultFaultCode;
    if (!value.empty() && !parse_u16(value, f.code)) throw bad;
  } else if (kind == "heartbeat") {
    f.kind = Kind::kHeartbeatLost;
    if (!value.empty()) throw bad;
  } else if (kind == "sdo-abort") {
    f.kind = Kind::kSdoAbort;
    if (value.empty() || !parse_u16(value, f.object)) throw bad;
  } else {
    throw bad;
  }
  if (timed) {
    const std::size_t dash = when.find('-');
    if (!parse_number(when.substr(0, dash), f.at_s)) throw bad;
    if (dash != std::string::npos) {
      if (f.kind == Kind::kFault || !parse_number(when.substr(dash + 1), f.until_s) ||
          f.until_s <= f.at_s) {
        throw bad;
      }
    }
  }
  return f;
}

}  // namespace sb::cli
