// All-or-none activation (tools/upload/activation.hpp) against six StrutNodes, without a bus: the
// host's frames go to every board, the boards step every 10 ms of the host's pauses. Every board
// holding the pool: all switch; one holding another version: nobody is even asked; one refusing
// after the check (it rolls): the others are switched back; a rogue key: nobody switches.
#include <gtest/gtest.h>

#include <memory>

#include "tests/unit/fake_verifier.hpp"
#include "tests/unit/strut_bench.hpp"
#include "tools/upload/activation.hpp"

namespace sb::upload {
namespace {

using fw::test::fake_key;
using fw::test::StrutBench;

const hal::PublicKey kRobot = fake_key(1);

CommandSigner signer(const hal::PublicKey& key) {
  return [key](std::span<const std::uint8_t> m) { return fw::test::fake_sign(m, key); };
}

class SixBoards final : public HostBus {
 public:
  SixBoards() {
    for (int s = 0; s < 6; ++s) {
      boards.push_back(std::make_unique<StrutBench>(s));
      boards.back()->entropy.state = static_cast<std::uint64_t>(s) + 1;
      boards.back()->node.set_pool_trust(&verifier, kRobot);
      EXPECT_TRUE(boards.back()->node.init());
    }
  }
  void send(const std::vector<hal::CanFrame>& frames) override {
    for (const hal::CanFrame& f : frames) {
      for (auto& b : boards) b->push(f);
    }
  }
  bool poll(hal::CanFrame& out) override {
    if (inbox_.empty()) return false;
    out = inbox_.front();
    inbox_.erase(inbox_.begin());
    return true;
  }
  std::uint64_t now_us() override { return now_us_; }
  void pause_ms(int ms) override {
    for (int i = 0; i < ms; ++i) {
      now_us_ += 1000;
      if (now_us_ % 10'000 != 0) continue;
      for (auto& b : boards) {
        b->cycle();
        for (std::size_t k = 0; k < b->can.sent.size(); ++k) {
          const hal::CanFrame& f = b->can.sent[k];
          const auto c = fw::proto::class_of(f.id);
          if (c == fw::proto::MsgClass::kUploadReply || c == fw::proto::MsgClass::kSignedCommand) {
            inbox_.push_back(f);
          }
        }
        b->can.sent.clear();
      }
    }
  }

  // The same signed pool in slot 0 of every board.
  fw::Pool put_everywhere(std::uint32_t version) {
    const fw::Pool p = fw::make_pool(version, fw::test::ramp_targets(0.7f, 0.002f));
    const auto rec = fw::test::fake_signed_record(p, kRobot);
    for (auto& b : boards) EXPECT_TRUE(b->store.write(0, rec));
    return p;
  }
  std::vector<std::uint32_t> versions() const {
    std::vector<std::uint32_t> v;
    for (const auto& b : boards) v.push_back(b->node.active_pool().version);
    return v;
  }

  fw::test::FakeVerifier verifier;
  std::vector<std::unique_ptr<StrutBench>> boards;

 private:
  std::vector<hal::CanFrame> inbox_;
  std::uint64_t now_us_ = 0;
};

const std::vector<int> kAll{0, 1, 2, 3, 4, 5};
const std::vector<std::uint32_t> kBuiltin(6, 7u);  // StrutBench's built-in pool is version 7

TEST(Activation, EveryBoardHoldingThePoolSwitches) {
  SixBoards bus;
  const fw::Pool p = bus.put_everywhere(4242);
  const ActivationReport r =
      activate_all_or_none(bus, p.version, p.crc32, kAll, signer(kRobot), CommandClientConfig{});
  EXPECT_TRUE(r.ok);
  EXPECT_TRUE(r.attempted);
  EXPECT_FALSE(r.rolled_back);
  ASSERT_EQ(r.boards.size(), 6u);
  for (const ActivationBoard& b : r.boards) EXPECT_EQ(b.text, "activated") << b.strut;
  bus.pause_ms(20);
  EXPECT_EQ(bus.versions(), std::vector<std::uint32_t>(6, 4242u));
  for (const auto& b : bus.boards) EXPECT_EQ(b->store.active, 0);
  // Again: nothing to change, still all ok.
  const ActivationReport again =
      activate_all_or_none(bus, p.version, p.crc32, kAll, signer(kRobot), CommandClientConfig{});
  EXPECT_TRUE(again.ok);
  EXPECT_EQ(again.boards[3].text, "already active");
  EXPECT_EQ(again.robot_id, fw::test::kTestRobot);
}

TEST(Activation, OneBoardHoldingAnotherVersionStopsItForAll) {
  SixBoards bus;
  const fw::Pool p = bus.put_everywhere(4242);
  const fw::Pool other = fw::make_pool(4343, fw::test::ramp_targets(0.8f, 0.001f));
  ASSERT_TRUE(bus.boards[4]->store.write(0, fw::test::fake_signed_record(other, kRobot)));
  const ActivationReport r =
      activate_all_or_none(bus, p.version, p.crc32, kAll, signer(kRobot), CommandClientConfig{});
  EXPECT_FALSE(r.ok);
  EXPECT_FALSE(r.attempted);
  EXPECT_EQ(r.boards[4].text.rfind("does not hold version 4242", 0), 0u) << r.boards[4].text;
  EXPECT_NE(r.boards[4].text.find("version 4343"), std::string::npos) << r.boards[4].text;
  EXPECT_EQ(r.boards[0].text, "holds it; not activated (another board does not)");
  bus.pause_ms(20);
  EXPECT_EQ(bus.versions(), kBuiltin);
  for (const auto& b : bus.boards) {
    EXPECT_EQ(b->node.commands().stats().challenges_drawn, 0u) << "no command was sent";
  }
}

TEST(Activation, ABoardThatRefusesAfterTheCheckRollsTheOthersBack) {
  SixBoards bus;
  const fw::Pool p = bus.put_everywhere(4242);
  // Strut 2 rolls: it holds the pool but refuses to switch.
  StrutBench& rolling = *bus.boards[2];
  const int face = 4;
  rolling.set_contacts(topo::face_node_mask(face));
  rolling.set_goal(fw::to_vec3f(topo::kFaceList[face].edge_outward_x6(0)));
  bus.pause_ms(100);
  ASSERT_EQ(rolling.node.telemetry().fault_word, 0) << "rolling";
  const ActivationReport r =
      activate_all_or_none(bus, p.version, p.crc32, kAll, signer(kRobot), CommandClientConfig{});
  EXPECT_FALSE(r.ok);
  EXPECT_TRUE(r.attempted);
  EXPECT_TRUE(r.rolled_back);
  EXPECT_EQ(r.boards[2].text, "refused: rolling");
  EXPECT_EQ(r.boards[0].text, "activated, then rolled back (another board failed): done");
  bus.pause_ms(20);
  EXPECT_EQ(bus.versions(), kBuiltin) << "none runs the new pool";
  for (int s : {0, 1, 3, 4, 5}) EXPECT_EQ(bus.boards[s]->store.active, -1) << s;
}

TEST(Activation, ARogueKeySwitchesNobody) {
  SixBoards bus;
  const fw::Pool p = bus.put_everywhere(4242);
  const ActivationReport r = activate_all_or_none(bus, p.version, p.crc32, kAll,
                                                  signer(fake_key(9)), CommandClientConfig{});
  EXPECT_FALSE(r.ok);
  EXPECT_FALSE(r.rolled_back) << "nobody switched";
  for (const ActivationBoard& b : r.boards) EXPECT_EQ(b.text, "refused: bad_signature");
  bus.pause_ms(20);
  EXPECT_EQ(bus.versions(), kBuiltin);
}

}  // namespace
}  // namespace sb::upload
