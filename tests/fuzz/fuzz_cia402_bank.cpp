// libFuzzer target: the board's CiA 402 master (Cia402DriveBank and its SDO client) on a drive bus
// with four of the simulator's virtual drives, as in HIL. The input interleaves nominal 10 ms
// cycles with frames lost either way, arbitrary frames on the bus, drive faults, lost heartbeats,
// EMCYs, drives that reboot, targets of any value and e-stops. After every step:
//   - while quick stop is asked, every RPDO1 the bank sends carries the quick stop controlword,
//     and no drive is walked toward enabled;
//   - its heartbeat is never more than a period and a cycle apart.
// ASan and UBSan check the rest: no crash, no overflow, no undefined behaviour.
#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "firmware/config.hpp"
#include "firmware/drives/cia402/canopen.hpp"
#include "firmware/drives/cia402/cia402_drive_bank.hpp"
#include "firmware/drives/cia402/cia402_profile.hpp"
#include "firmware/drives/cia402/drive_bus_map.hpp"
#include "sim_hal/canopen/virtual_cia402_drive.hpp"
#include "tests/fuzz/fuzz_input.hpp"
#include "tests/unit/firmware_fakes.hpp"

namespace {

using namespace sb;
namespace co = fw::canopen;
namespace c4 = fw::cia402;
constexpr std::uint64_t kCycle_us = 10'000;
constexpr int kDrives = c4::kDrivesPerBus;

struct Bus {
  Bus() : bank(clock, config.drive, config.rest_length, config.feedback_timeout_us) {
    port.clock = &clock;
    for (int k = 0; k < kDrives; ++k) boot(k);
  }
  void boot(int k) {
    sim::VirtualDriveConfig c;
    c.node_id = c4::drive_node_id(k);
    drives[static_cast<std::size_t>(k)] = std::make_unique<sim::VirtualCia402Drive>(c);
  }

  fw::FirmwareConfig config{};
  fw::test::FakeClock clock;
  fw::test::FakeCanPort port;
  c4::Cia402DriveBank bank;
  std::array<std::unique_ptr<sim::VirtualCia402Drive>, kDrives> drives;
  std::vector<hal::CanFrame> to_bank;  // read by the bank at its next cycle
  std::uint64_t last_heartbeat_us = 0;
  bool heard_heartbeat = false;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::Input in(data, size);
  Bus b;
  const std::uint64_t heartbeat_bound_us =
      std::uint64_t{b.config.drive.master_heartbeat_ms} * 1000u + kCycle_us;
  bool quick_stop = false;
  for (int cycle = 0; cycle < 3000 && !in.empty(); ++cycle) {
    const std::uint8_t op = in.u8();
    bool drop_to_drives = false;
    bool drop_to_bank = false;
    switch (op % 12) {
      case 0:
        quick_stop = !quick_stop;
        break;
      case 1:
        drop_to_drives = true;
        break;
      case 2:
        drop_to_bank = true;
        break;
      case 3: {  // an arbitrary frame, as a drive or another node might send
        hal::CanFrame f{.id = static_cast<std::uint16_t>(in.u16() & hal::kMaxStandardId),
                        .dlc = static_cast<std::uint8_t>(in.u8() % 9)};
        for (auto& byte : f.data) byte = in.u8();
        b.to_bank.push_back(f);
        break;
      }
      case 4:
        b.drives[in.u8() % kDrives]->inject_fault(in.u16());
        break;
      case 5:
        b.drives[in.u8() % kDrives]->set_heartbeat_lost((in.u8() & 1) != 0);
        break;
      case 6: {
        std::vector<hal::CanFrame> out;
        b.drives[in.u8() % kDrives]->send_emcy(in.u16(), out);
        b.to_bank.insert(b.to_bank.end(), out.begin(), out.end());
        break;
      }
      case 7:
        b.boot(in.u8() % kDrives);
        break;
      case 8: {  // any target, in or out of range: the bank must keep to its limits
        const auto raw = static_cast<std::int16_t>(in.u16());
        b.bank.drive(in.u8() % kDrives).command_rest_length(static_cast<float>(raw) * 1e-3f);
        break;
      }
      default:
        break;
    }
    b.clock.advance_us(kCycle_us);
    const std::uint64_t now = b.clock.now_us();
    for (const hal::CanFrame& f : b.to_bank) {
      if (!drop_to_bank) b.bank.on_frame(f);
    }
    b.to_bank.clear();
    const std::size_t sent_before = b.port.sent_total;
    b.bank.step(now, quick_stop, b.port);
    const std::size_t fresh = b.port.sent_total - sent_before;
    std::vector<hal::CanFrame> sent;
    for (std::size_t i = b.port.sent.size() - std::min(fresh, b.port.sent.size());
         i < b.port.sent.size(); ++i) {
      sent.push_back(b.port.sent[i]);
    }
    for (const hal::CanFrame& f : sent) {
      const std::uint16_t function = f.id & co::kFunctionMask;
      if (f.id == co::kCobHeartbeatBase + c4::kMasterNodeId) {
        fuzz::check(!b.heard_heartbeat || now - b.last_heartbeat_us <= heartbeat_bound_us,
                    "the board's heartbeat came later than a period and a cycle");
        b.heard_heartbeat = true;
        b.last_heartbeat_us = now;
      }
      if (function == co::kCobRpdo1Base && f.dlc >= 6) {
        const auto cw = static_cast<std::uint16_t>(f.data[0] | (f.data[1] << 8));
        if (quick_stop)
          fuzz::check(cw == c4::kCmdQuickStop, "quick stop asked, other command sent");
      }
    }
    if (b.heard_heartbeat) {
      fuzz::check(now - b.last_heartbeat_us <= heartbeat_bound_us, "the board's heartbeat stopped");
    }
    // The drives hear the cycle's frames, act on the SYNC and answer at the next cycle.
    for (auto& d : b.drives) {
      std::vector<hal::CanFrame> out;
      if (!drop_to_drives) {
        for (const hal::CanFrame& f : sent) d->on_frame(f, now, out);
      }
      d->tick(now, out);
      d->set_measured(d->commanded_rest_length_m(), 100.0, false);
      b.to_bank.insert(b.to_bank.end(), out.begin(), out.end());
    }
  }
  return 0;
}
