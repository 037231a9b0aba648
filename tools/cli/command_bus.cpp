#include "tools/cli/command_bus.hpp"

#include <array>
#include <chrono>
#include <optional>
#include <stdexcept>
#include <thread>

#include <nlohmann/json.hpp>
#include "firmware/control/pool.hpp"
#include "firmware/protocol/messages.hpp"
#include "hal/linux/monotonic_clock.hpp"

namespace sb::cli {
namespace {

std::string hex32(std::uint32_t v) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%08x", v);
  return buf;
}

void send_all(hal::SocketCanPort& port, const std::vector<hal::CanFrame>& frames,
              const std::string& bus) {
  if (frames.empty()) return;
  const hal::CanBatchResult r = port.send_batch(frames, 20'000);
  if (r.status == hal::CanStatus::kDown) throw std::runtime_error(bus + ": interface went down");
  // Frames that did not fit are not resent here: the client's timeouts repeat the round.
}

}  // namespace

hal::SocketCanOpenResult open_command_port(const std::string& bus) {
  hal::SocketCanOpenResult opened = hal::SocketCanPort::open(bus.c_str());
  if (!opened.port) throw std::runtime_error(opened.error.message());
  const std::array<hal::CanFilter, 2> filters{{
      {fw::proto::make_can_id(fw::proto::MsgClass::kUploadReply, 0), fw::proto::kClassMask},
      {fw::proto::message(fw::proto::MsgId::kCommandReply).id_base(),
       static_cast<std::uint16_t>(fw::proto::kClassMask | 0x40u)},
  }};
  if (!opened.port->set_filters(filters)) {
    throw std::runtime_error(bus + ": refused the CAN filters");
  }
  return opened;
}

std::vector<upload::CommandBoardResult> run_command(
    hal::SocketCanPort& port, const std::string& bus, fw::command::Command command,
    std::uint32_t pool_version, std::uint32_t pool_crc32, const std::vector<int>& struts,
    const policies::KeyPair& key, int session) {
  upload::CommandClient client(
      command, pool_version, pool_crc32, struts,
      [&key](std::span<const std::uint8_t> m) { return policies::sign_message(m, key); },
      upload::CommandClientConfig{.session = session});
  send_all(port, client.start(hal::monotonic_now_us()), bus);
  while (!client.done()) {
    hal::CanFrame f;
    hal::CanStatus st;
    while ((st = port.poll(f)) == hal::CanStatus::kOk) {
      send_all(port, client.on_frame(f, hal::monotonic_now_us()), bus);
    }
    if (st == hal::CanStatus::kDown) throw std::runtime_error(bus + ": interface went down");
    send_all(port, client.poll(hal::monotonic_now_us()), bus);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return client.results();
}

std::vector<HeldReport> check_held(hal::SocketCanPort& port, const std::string& bus,
                                   std::uint32_t pool_version, std::uint32_t pool_crc32,
                                   const std::vector<int>& struts, int session, int wait_ms) {
  std::uint8_t targets = 0;
  for (int s : struts) targets = static_cast<std::uint8_t>(targets | (1u << s));
  hal::CanFrame query;
  fw::proto::encode(fw::proto::PoolQueryMsg{.session = session, .targets = targets}, query);
  if (port.send(query, 20'000) != hal::CanStatus::kOk) {
    throw std::runtime_error(bus + ": could not send pool_query");
  }
  std::array<std::array<std::optional<fw::proto::PoolSlotMsg>, 2>, 6> slots{};
  const std::uint64_t end_us =
      hal::monotonic_now_us() + static_cast<std::uint64_t>(wait_ms) * 1000u;
  while (hal::monotonic_now_us() < end_us) {
    hal::CanFrame f;
    fw::proto::PoolSlotMsg m;
    while (port.poll(f) == hal::CanStatus::kOk) {
      if (fw::proto::decode(f, m) && m.strut >= 0 && m.strut < 6 && m.slot < 2) {
        slots[m.strut][m.slot] = m;
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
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

ActivationReport activate_all_or_none(hal::SocketCanPort& port, const std::string& bus,
                                      std::uint32_t pool_version, std::uint32_t pool_crc32,
                                      const std::vector<int>& struts, const policies::KeyPair& key,
                                      int session) {
  ActivationReport report;
  const std::vector<HeldReport> held =
      check_held(port, bus, pool_version, pool_crc32, struts, session);
  bool all_hold = true;
  for (const HeldReport& h : held) all_hold = all_hold && h.holds;
  if (!all_hold) {
    for (const HeldReport& h : held) {
      report.boards.push_back(
          {h.strut, false, h.holds ? "holds it; not activated (another board does not)" : h.why});
    }
    return report;
  }
  report.attempted = true;
  const std::vector<upload::CommandBoardResult> results = run_command(
      port, bus, fw::command::Command::kActivate, pool_version, pool_crc32, struts, key, session);
  bool all_done = true;
  std::vector<int> switched;
  for (const upload::CommandBoardResult& r : results) {
    all_done = all_done && r.done();
    if (r.changed()) switched.push_back(r.strut);
    report.counter = std::max(report.counter, r.counter);
  }
  std::vector<upload::CommandBoardResult> undone;
  if (!all_done && !switched.empty()) {
    undone = run_command(port, bus, fw::command::Command::kRollBack, 0, 0, switched, key, session);
    report.rolled_back = true;
  }
  for (const upload::CommandBoardResult& r : results) {
    ActivationBoard b;
    b.strut = r.strut;
    b.ok = all_done && r.done();
    if (all_done) {
      b.text = r.changed() ? "activated" : "already active";
    } else if (r.changed()) {
      b.text = "activated, then rolled back (another board failed): ";
      for (const upload::CommandBoardResult& u : undone) {
        if (u.strut == r.strut) b.text += upload::describe(u);
      }
    } else {
      b.text = r.done() ? "already active (kept)" : upload::describe(r);
    }
    report.boards.push_back(b);
  }
  report.ok = all_done;
  return report;
}

void print_activation(const ActivationReport& r, bool json) {
  if (json) {
    nlohmann::json j;
    j["ok"] = r.ok;
    j["attempted"] = r.attempted;
    j["rolled_back"] = r.rolled_back;
    j["counter"] = r.counter;
    nlohmann::json boards = nlohmann::json::array();
    for (const ActivationBoard& b : r.boards) {
      boards.push_back({{"strut", b.strut}, {"ok", b.ok}, {"text", b.text}});
    }
    j["boards"] = boards;
    std::printf("%s\n", j.dump(2).c_str());
    return;
  }
  for (const ActivationBoard& b : r.boards) std::printf("strut %d: %s\n", b.strut, b.text.c_str());
  std::printf("activation: %s\n", r.ok           ? "every board runs the pool"
                                  : !r.attempted ? "not sent: nobody switched"
                                  : r.rolled_back
                                      ? "failed: the boards that switched were rolled back"
                                      : "failed: nobody switched");
}

}  // namespace sb::cli
