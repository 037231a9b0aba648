#include "tools/upload/activation.hpp"

#include <algorithm>
#include <array>
#include <cstdio>
#include <optional>

#include "firmware/control/pool.hpp"
#include "firmware/protocol/messages.hpp"

namespace sb::upload {
namespace {

std::string hex32(std::uint32_t v) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%08x", v);
  return buf;
}

}  // namespace

std::vector<CommandBoardResult> run_command(HostBus& bus, fw::command::Command command,
                                            std::uint32_t pool_version, std::uint32_t pool_crc32,
                                            const std::vector<int>& struts,
                                            const CommandSigner& signer,
                                            const CommandClientConfig& config) {
  CommandClient client(command, pool_version, pool_crc32, struts, signer, config);
  bus.send(client.start(bus.now_us()));
  while (!client.done()) {
    hal::CanFrame f;
    while (bus.poll(f)) bus.send(client.on_frame(f, bus.now_us()));
    bus.send(client.poll(bus.now_us()));
    bus.pause_ms(1);
  }
  return client.results();
}

std::vector<HeldReport> check_held(HostBus& bus, std::uint32_t pool_version,
                                   std::uint32_t pool_crc32, const std::vector<int>& struts,
                                   int session, int wait_ms) {
  std::uint8_t targets = 0;
  for (int s : struts) targets = static_cast<std::uint8_t>(targets | (1u << s));
  hal::CanFrame query;
  fw::proto::encode(fw::proto::PoolQueryMsg{.session = session, .targets = targets}, query);
  bus.send({query});
  std::array<std::array<std::optional<fw::proto::PoolSlotMsg>, 2>, 6> slots{};
  const std::uint64_t end_us = bus.now_us() + static_cast<std::uint64_t>(wait_ms) * 1000u;
  while (bus.now_us() < end_us) {
    hal::CanFrame f;
    fw::proto::PoolSlotMsg m;
    while (bus.poll(f)) {
      if (fw::proto::decode(f, m) && m.strut >= 0 && m.strut < 6 && m.slot < 2) {
        slots[m.strut][m.slot] = m;
      }
    }
    bus.pause_ms(2);
  }
  std::vector<HeldReport> out;
  for (int s : struts) {
    HeldReport r;
    r.strut = s;
    std::string seen;
    for (int k = 0; k < 2; ++k) {
      const auto& m = slots[s][k];
      if (!m) continue;
      const bool valid = m->state == static_cast<std::uint8_t>(fw::PoolError::kOk);
      if (valid && m->pool_version == (pool_version & 0xFFFFFFu) && m->pool_crc32 == pool_crc32) {
        r.holds = true;
      }
      if (!seen.empty()) seen += ", ";
      seen +=
          "slot " + std::to_string(k) + ": " +
          (m->state == static_cast<std::uint8_t>(fw::PoolError::kEmpty)
               ? std::string("empty")
               : "version " + std::to_string(m->pool_version) + " crc32 " + hex32(m->pool_crc32) +
                     (valid ? ""
                            : std::string(" (") +
                                  fw::to_string(static_cast<fw::PoolError>(m->state)) + ")"));
    }
    if (!r.holds) {
      r.why = seen.empty() ? "silent to pool_query"
                           : "does not hold version " + std::to_string(pool_version) + " crc32 " +
                                 hex32(pool_crc32) + " (" + seen + ")";
    }
    out.push_back(r);
  }
  return out;
}

ActivationReport activate_all_or_none(HostBus& bus, std::uint32_t pool_version,
                                      std::uint32_t pool_crc32, const std::vector<int>& struts,
                                      const CommandSigner& signer,
                                      const CommandClientConfig& config) {
  ActivationReport report;
  const std::vector<HeldReport> held =
      check_held(bus, pool_version, pool_crc32, struts, config.session);
  bool all_hold = true;
  for (const HeldReport& h : held) all_hold = all_hold && h.holds;
  if (!all_hold) {
    for (const HeldReport& h : held) {
      ActivationBoard b;
      b.strut = h.strut;
      b.text = h.holds ? "holds it; not activated (another board does not)" : h.why;
      report.boards.push_back(b);
    }
    return report;
  }
  report.attempted = true;
  const std::vector<CommandBoardResult> results = run_command(
      bus, fw::command::Command::kActivate, pool_version, pool_crc32, struts, signer, config);
  bool all_done = true;
  std::vector<int> switched;
  for (const CommandBoardResult& r : results) {
    all_done = all_done && r.done();
    if (r.changed()) switched.push_back(r.strut);
    if (r.outcome == CommandOutcome::kAnswered) report.robot_id = r.robot_id;
  }
  std::vector<CommandBoardResult> undone;
  if (!all_done && !switched.empty()) {
    undone = run_command(bus, fw::command::Command::kRollBack, 0, 0, switched, signer, config);
    report.rolled_back = true;
  }
  for (const CommandBoardResult& r : results) {
    ActivationBoard b;
    b.strut = r.strut;
    b.ok = all_done && r.done();
    if (all_done) {
      b.text = r.changed() ? "activated" : "already active";
    } else if (r.changed()) {
      b.text = "activated, then rolled back (another board failed): ";
      for (const CommandBoardResult& u : undone) {
        if (u.strut == r.strut) b.text += describe(u);
      }
    } else {
      b.text = r.done() ? "already active (kept)" : describe(r);
    }
    report.boards.push_back(b);
  }
  report.ok = all_done;
  return report;
}

}  // namespace sb::upload
