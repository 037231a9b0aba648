#include "tools/cli/hil_storm.hpp"

#include <algorithm>
#include <array>
#include <stdexcept>

#include "firmware/protocol/message_table.hpp"
#include "hal/linux/socketcan_port.hpp"

namespace sb::cli {
namespace {

constexpr auto kStormStream = static_cast<sim::RngStream>(0x53544F524D);  // "STORM"
// A late tick sends at most this many at once, so the storm stays bounded in bursts too. At the
// hil loop's 20 Hz that is 10,240 frames a second, more than a full 1 Mbit/s bus carries.
constexpr std::uint64_t kMaxBurst = 512;

// Left out: a random frame anywhere in the e-stop class (0x000-0x07F) latches every board by
// design (a stop is honoured whatever sent it, and a frame of the class that cannot be read may
// have been one), so a storm on it measures a robot standing still; the e-stop under a storm is a
// test of its own. The reserved host-control id, whose unsigned clear once released them, too.
constexpr std::uint16_t kHostControlId =
    fw::proto::make_can_id(fw::proto::MsgClass::kHostControl, 0);
static_assert(kHostControlId == 0x500);

}  // namespace

FrameStorm::FrameStorm(const std::string& iface, double frames_per_s, std::uint64_t seed)
    : frames_per_s_(frames_per_s), rng_(seed, kStormStream) {
  hal::SocketCanOpenResult r = hal::SocketCanPort::open(iface.c_str());
  if (!r.port) throw std::runtime_error(std::string("frame storm: ") + r.error.message());
  port_ = std::move(r.port);
  // It only sends: accept as little as possible so its receive queue costs the kernel nothing.
  const std::array<hal::CanFilter, 1> nothing{{{hal::kMaxStandardId, hal::kMaxStandardId}}};
  port_->set_filters(nothing);
  batch_.reserve(kMaxBurst);
}

FrameStorm::~FrameStorm() = default;

void FrameStorm::tick(std::uint64_t now_us) {
  if (start_us_ == 0) start_us_ = now_us;
  const auto target =
      static_cast<std::uint64_t>(frames_per_s_ * static_cast<double>(now_us - start_us_) * 1e-6);
  const std::uint64_t n = std::min(target > due_ ? target - due_ : 0, kMaxBurst);
  due_ = std::max(due_, target);
  if (n == 0) return;
  batch_.clear();
  for (std::uint64_t i = 0; i < n; ++i) {
    hal::CanFrame f;
    do {
      f.id = static_cast<std::uint16_t>(rng_.uniform01() * (hal::kMaxStandardId + 1));
    } while (fw::proto::class_of(f.id) == fw::proto::MsgClass::kEstop || f.id == kHostControlId);
    f.dlc = static_cast<std::uint8_t>(rng_.uniform01() * (hal::kMaxDataBytes + 1));
    for (auto& b : f.data) b = static_cast<std::uint8_t>(rng_.uniform01() * 256.0);
    batch_.push_back(f);
  }
  const hal::CanBatchResult r = port_->send_batch(batch_, 0);
  sent_ += r.frames;
  refused_ += batch_.size() - r.frames;
}

}  // namespace sb::cli
