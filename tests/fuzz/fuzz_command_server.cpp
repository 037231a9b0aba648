// libFuzzer target: one board's CommandServer while the input interleaves challenge queries from
// any session, signed commands (robot key or a rogue's; naming the live challenge, an old one, a
// dead one from before a restart, or a made-up one; frames dropped, duplicated, out of order),
// raw frames of the class, host repeats, time, a slow worker, entropy failures and restarts. A
// model of every challenge the board gave says what may act; after every step it holds that:
//   - an effect comes only from a command signed by the robot key naming a challenge the board
//     gave since its last restart, and each challenge yields at most one effect;
//   - once the frames stop, the server is idle again within its frame timeout and a step per
//     session.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <set>
#include <vector>

#include "firmware/command/command_server.hpp"
#include "firmware/command/signed_command.hpp"
#include "firmware/protocol/messages.hpp"
#include "tests/fuzz/fuzz_input.hpp"
#include "tests/unit/fake_verifier.hpp"
#include "tests/unit/firmware_fakes.hpp"
#include "tests/unit/signed_commands.hpp"
#include "tests/unit/strut_bench.hpp"

namespace {

using namespace sb;
namespace proto = fw::proto;
using fw::command::Command;
constexpr int kStrut = 2;

struct Board {
  Board() {
    trust.verifier = &verifier;
    trust.robot_key = robot;
    const fw::Pool p = fw::make_pool(10, fw::test::ramp_targets(0.7f, 0.001f));
    pool_version = p.version;
    pool_crc32 = p.crc32;
    store.write(0, fw::test::fake_signed_record(p, robot));
  }
  void boot(bool slow_worker) {
    server.emplace(kStrut, can, store, trust, fw::RestLengthLimits{}, fw::CommandConfig{},
                   &entropy);
    if (slow_worker) server->set_worker(worker);
    alive.clear();
  }
  // Every challenge the board sent since the last look.
  void collect() {
    for (std::size_t i = seen; i < can.sent.size(); ++i) {
      proto::CommandChallengeMsg m;
      if (proto::decode(can.sent[i], m)) {
        alive.insert(m.challenge);
        ever.push_back(m.challenge);
      }
    }
    seen = can.sent.size();
  }
  std::uint32_t last_reply_tag() const {
    for (std::size_t i = can.sent.size(); i > 0; --i) {
      proto::CommandReplyMsg m;
      if (proto::decode(can.sent[i - 1], m)) return m.challenge_tag;
    }
    return 0;
  }

  fw::test::FakeCanPort can;
  fw::test::FakeStore store;
  fw::test::FakeEntropy entropy;
  fw::test::FakeVerifier verifier;
  fw::test::ManualWorker worker;
  fw::PoolTrust trust;
  const hal::PublicKey robot = fw::test::fake_key(1);
  const hal::PublicKey rogue = fw::test::fake_key(2);
  std::uint32_t pool_version = 0;
  std::uint32_t pool_crc32 = 0;
  std::optional<fw::CommandServer> server;
  std::size_t seen = 0;
  std::set<std::uint64_t> alive;        // given since the last restart
  std::vector<std::uint64_t> ever;      // every one given, in order
  std::set<std::uint32_t> signed_tags;  // challenges named by robot-key commands
  std::set<std::uint32_t> effect_tags;  // challenges that acted
  std::set<std::uint32_t> alive_tags() const {
    std::set<std::uint32_t> t;
    for (const std::uint64_t c : alive) t.insert(static_cast<std::uint32_t>(c));
    return t;
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::Input in(data, size);
  Board b;
  const bool slow = (in.u8() & 1) != 0;
  b.boot(slow);
  std::uint64_t now = 1'000'000;
  std::vector<hal::CanFrame> last;  // the last command's frames, for a host's repeat
  for (int op_count = 0; op_count < 300 && !in.empty(); ++op_count) {
    const std::uint8_t op = in.u8();
    switch (op % 9) {
      case 0:  // a query from any session
        b.server->on_frame(
            fw::test::challenge_query(static_cast<std::uint8_t>(in.u8() & 0x3F) | (1u << kStrut),
                                      in.u8() % proto::kUploadSessions),
            now);
        break;
      case 1: {  // a signed command
        const std::uint8_t pick = in.u8();
        std::uint64_t challenge = in.u16();
        if (!b.ever.empty() && pick % 4 != 0) challenge = b.ever[(pick / 4) % b.ever.size()];
        if (!b.ever.empty() && pick % 4 == 1) challenge = b.ever.back();
        const auto command = static_cast<Command>(2 + in.u8() % 4);
        fw::command::SignedCommand c{
            .command = command,
            .targets = static_cast<std::uint8_t>((in.u8() & 0x3F) | (1u << kStrut)),
            .session = static_cast<std::uint8_t>(in.u8() % proto::kUploadSessions),
            .pool_version = command == Command::kActivate ? b.pool_version : 0,
            .pool_crc32 = command == Command::kActivate ? b.pool_crc32 : 0};
        c = fw::test::naming(c, kStrut, challenge);
        const bool rogue = in.u8() % 5 == 0;
        if (!rogue) b.signed_tags.insert(static_cast<std::uint32_t>(challenge));
        last = fw::test::fake_signed_command(c, rogue ? b.rogue : b.robot);
        const std::size_t drop = in.u8();
        const std::size_t swap = in.u8();
        if (swap < last.size()) std::swap(last[swap], last[(swap + 1) % last.size()]);
        for (std::size_t i = 0; i < last.size(); ++i) {
          if (i != drop) b.server->on_frame(last[i], now);
        }
        break;
      }
      case 2: {  // a raw frame of the host's half of the class
        hal::CanFrame f{.id = static_cast<std::uint16_t>(0x480 + in.u8() % 0x40),
                        .dlc = static_cast<std::uint8_t>(in.u8() % 9)};
        for (auto& byte : f.data) byte = in.u8();
        b.server->on_frame(f, now);
        break;
      }
      case 3:  // time passes
        now += static_cast<std::uint64_t>(in.u16()) * 100u;
        break;
      case 4:  // the slow worker finishes its job
        b.worker.run_pending();
        break;
      case 5:
        b.entropy.fail = !b.entropy.fail;
        break;
      case 6:  // a restart: every challenge given before is dead
        b.worker.run_pending();
        b.boot(slow);
        break;
      case 7:  // the host repeats the last command
        for (const hal::CanFrame& f : last) b.server->on_frame(f, now);
        break;
      default:
        break;
    }
    b.collect();
    now += 10'000;
    const fw::CommandEffect effect =
        b.server->step(now, (op & 0x10) != 0, (op & 0x20) != 0, op_count);
    b.collect();
    if (effect != fw::CommandEffect::kNone) {
      const std::uint32_t tag = b.last_reply_tag();
      fuzz::check(b.signed_tags.count(tag) == 1, "an effect from a command the key did not sign");
      fuzz::check(b.alive_tags().count(tag) == 1,
                  "an effect naming a challenge this boot of the board never gave");
      fuzz::check(b.effect_tags.insert(tag).second, "one challenge acted twice");
      // SB_FUZZ_TRACE=1: say so, to see that the corpus reaches the checks above.
      if (std::getenv("SB_FUZZ_TRACE") != nullptr) std::fprintf(stderr, "effect\n");
    }
  }
  // Quiet: the frames stop and the worker keeps up; after the frame timeout and one step per
  // session (complete commands are judged one a step) the server is idle.
  now += fw::CommandConfig{}.frame_timeout_us + 10'000;
  for (int k = 0; k <= 2 * proto::kUploadSessions; ++k) {
    b.worker.run_pending();
    now += 10'000;
    b.server->step(now, true, false, 0);
  }
  fuzz::check(!b.server->busy(), "the server stayed busy with nothing arriving");
  return 0;
}
