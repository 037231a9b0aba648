// The master's SDO client (sdo_client.hpp) against CiA 301's SDO protocol, frame by frame with
// the spec's byte layouts written out: expedited download and upload, segmented upload with the
// toggle bit, the drive's abort, the timeout with its abort frame and bounded retries.
#include <gtest/gtest.h>

#include <initializer_list>

#include "firmware/drives/cia402/sdo_client.hpp"
#include "tests/unit/firmware_fakes.hpp"

namespace sb::fw::cia402 {
namespace {

using fw::test::FakeCanPort;

hal::CanFrame frame(std::uint16_t id, std::initializer_list<int> bytes) {
  hal::CanFrame f;
  f.id = id;
  f.dlc = static_cast<std::uint8_t>(bytes.size());
  int i = 0;
  for (int b : bytes) f.data[static_cast<std::size_t>(i++)] = static_cast<std::uint8_t>(b);
  return f;
}

class Cia402SdoClient : public ::testing::Test {
 protected:
  void SetUp() override { sdo.configure(3, 50'000, 2); }
  // The one frame step() sent, or a failure.
  hal::CanFrame step_one() {
    port.sent.clear();
    sdo.step(now_us, port);
    EXPECT_EQ(port.sent.size(), 1u);
    return port.sent.size() > 0 ? port.sent[0] : hal::CanFrame{};
  }
  SdoClient sdo;
  FakeCanPort port;
  std::uint64_t now_us = 1'000'000;
};

TEST_F(Cia402SdoClient, ExpeditedDownloadOfEachSize) {
  // ccs 1, n = 4 - size, e = 1, s = 1: 0x2F one byte, 0x2B two, 0x23 four.
  ASSERT_TRUE(sdo.download(0x6060, 0x00, 0x08, 1));
  EXPECT_EQ(step_one(), frame(0x603, {0x2F, 0x60, 0x60, 0x00, 0x08, 0, 0, 0}));
  EXPECT_EQ(sdo.status(), SdoStatus::kBusy);
  EXPECT_FALSE(sdo.upload(0x1000, 0)) << "one transfer at a time";
  EXPECT_TRUE(sdo.on_frame(frame(0x583, {0x60, 0x60, 0x60, 0x00, 0, 0, 0, 0})));
  EXPECT_EQ(sdo.status(), SdoStatus::kDone);
  sdo.clear();

  ASSERT_TRUE(sdo.download(0x1017, 0x00, 100, 2));
  EXPECT_EQ(step_one(), frame(0x603, {0x2B, 0x17, 0x10, 0x00, 0x64, 0x00, 0, 0}));
  sdo.on_frame(frame(0x583, {0x60, 0x17, 0x10, 0x00, 0, 0, 0, 0}));
  EXPECT_EQ(sdo.status(), SdoStatus::kDone);
  sdo.clear();

  ASSERT_TRUE(sdo.download(0x1400, 0x01, 0x8000'0203u, 4));
  EXPECT_EQ(step_one(), frame(0x603, {0x23, 0x00, 0x14, 0x01, 0x03, 0x02, 0x00, 0x80}));
  // Another node's answer and another object's answer are not this transfer's.
  EXPECT_FALSE(sdo.on_frame(frame(0x584, {0x60, 0x00, 0x14, 0x01, 0, 0, 0, 0})));
  sdo.on_frame(frame(0x583, {0x60, 0x00, 0x16, 0x01, 0, 0, 0, 0}));
  EXPECT_EQ(sdo.status(), SdoStatus::kBusy);
  sdo.on_frame(frame(0x583, {0x60, 0x00, 0x14, 0x01, 0, 0, 0, 0}));
  EXPECT_EQ(sdo.status(), SdoStatus::kDone);
}

TEST_F(Cia402SdoClient, ExpeditedUploadWithAndWithoutSize) {
  ASSERT_TRUE(sdo.upload(0x1000, 0x00));
  EXPECT_EQ(step_one(), frame(0x603, {0x40, 0x00, 0x10, 0x00, 0, 0, 0, 0}));
  // scs 2, n = 0, e = 1, s = 1: four bytes, the device type of a CiA 402 servo.
  sdo.on_frame(frame(0x583, {0x43, 0x00, 0x10, 0x00, 0x92, 0x01, 0x02, 0x00}));
  ASSERT_EQ(sdo.status(), SdoStatus::kDone);
  EXPECT_EQ(sdo.value(), 0x0002'0192u);
  EXPECT_EQ(sdo.data_size(), 4u);
  sdo.clear();

  ASSERT_TRUE(sdo.upload(0x6041, 0x00));
  step_one();
  sdo.on_frame(frame(0x583, {0x4B, 0x41, 0x60, 0x00, 0x37, 0x02, 0xEE, 0xEE}));  // n = 2
  ASSERT_EQ(sdo.status(), SdoStatus::kDone);
  EXPECT_EQ(sdo.value(), 0x0237u) << "only the indicated bytes";
  EXPECT_EQ(sdo.data_size(), 2u);
  sdo.clear();

  ASSERT_TRUE(sdo.upload(0x6061, 0x00));
  step_one();
  sdo.on_frame(frame(0x583, {0x4F, 0x61, 0x60, 0x00, 0x08, 0xEE, 0xEE, 0xEE}));  // n = 3
  EXPECT_EQ(sdo.value(), 0x08u);
  sdo.clear();

  ASSERT_TRUE(sdo.upload(0x6502, 0x00));
  step_one();
  sdo.on_frame(frame(0x583, {0x42, 0x02, 0x65, 0x00, 0x85, 0x00, 0x00, 0x00}));  // e, no size
  EXPECT_EQ(sdo.value(), 0x85u);
  EXPECT_EQ(sdo.data_size(), 4u);
}

TEST_F(Cia402SdoClient, SegmentedUploadTogglesAndAssemblesTheData) {
  // 0x1008 manufacturer device name, 11 bytes: "SUPERball 4".
  ASSERT_TRUE(sdo.upload(0x1008, 0x00));
  EXPECT_EQ(step_one(), frame(0x603, {0x40, 0x08, 0x10, 0x00, 0, 0, 0, 0}));
  // scs 2, e = 0, s = 1: segmented, size 11 in bytes 4..7.
  sdo.on_frame(frame(0x583, {0x41, 0x08, 0x10, 0x00, 11, 0, 0, 0}));
  EXPECT_EQ(sdo.status(), SdoStatus::kBusy);
  // Upload segment request: ccs 3, t = 0.
  EXPECT_EQ(step_one(), frame(0x603, {0x60, 0, 0, 0, 0, 0, 0, 0}));
  // Segment, t = 0, n = 0, c = 0: seven bytes.
  sdo.on_frame(frame(0x583, {0x00, 'S', 'U', 'P', 'E', 'R', 'b', 'a'}));
  EXPECT_EQ(step_one(), frame(0x603, {0x70, 0, 0, 0, 0, 0, 0, 0})) << "t = 1";
  // t = 1, n = 3 (four bytes), c = 1: 0x10 | 3 << 1 | 1.
  sdo.on_frame(frame(0x583, {0x17, 'l', 'l', ' ', '4', 0, 0, 0}));
  ASSERT_EQ(sdo.status(), SdoStatus::kDone);
  EXPECT_EQ(sdo.data_size(), 11u);
  EXPECT_EQ(std::string(reinterpret_cast<const char*>(sdo.data().data()), 11), "SUPERball 4");
  EXPECT_EQ(sdo.value(), 0x4550'5553u) << "the first four bytes, little endian";
}

TEST_F(Cia402SdoClient, SegmentWithTheWrongToggleIsAbortedToTheDrive) {
  ASSERT_TRUE(sdo.upload(0x1008, 0x00));
  step_one();
  sdo.on_frame(frame(0x583, {0x40, 0x08, 0x10, 0x00, 0, 0, 0, 0}));  // segmented, no size
  step_one();
  sdo.on_frame(frame(0x583, {0x10, 'x', 'x', 'x', 'x', 'x', 'x', 'x'}));  // t = 1, expected 0
  ASSERT_EQ(sdo.status(), SdoStatus::kAborted);
  EXPECT_EQ(sdo.abort_code(), 0x0503'0000u);
  EXPECT_EQ(step_one(), frame(0x603, {0x80, 0x08, 0x10, 0x00, 0x00, 0x00, 0x03, 0x05}));
}

TEST_F(Cia402SdoClient, SegmentedSizeThatDoesNotMatchIsAborted) {
  ASSERT_TRUE(sdo.upload(0x1008, 0x00));
  step_one();
  sdo.on_frame(frame(0x583, {0x41, 0x08, 0x10, 0x00, 9, 0, 0, 0}));
  step_one();
  sdo.on_frame(frame(0x583, {0x05, 'a', 'b', 'c', 'd', 'e', 0, 0}));  // n = 2, c: 5 bytes of 9
  ASSERT_EQ(sdo.status(), SdoStatus::kAborted);
  EXPECT_EQ(sdo.abort_code(), 0x0607'0010u);
}

TEST_F(Cia402SdoClient, TheDrivesAbortEndsTheTransferWithItsCode) {
  ASSERT_TRUE(sdo.download(0x607D, 0x02, 0x7FFF'FFFF, 4));
  step_one();
  // scs 4, the mux, abort code 0x06090031 value too high.
  sdo.on_frame(frame(0x583, {0x80, 0x7D, 0x60, 0x02, 0x31, 0x00, 0x09, 0x06}));
  ASSERT_EQ(sdo.status(), SdoStatus::kAborted);
  EXPECT_EQ(sdo.abort_code(), 0x0609'0031u);
  EXPECT_STREQ(sdo_abort_text(sdo.abort_code()), "value of parameter written too high");
  port.sent.clear();
  sdo.step(now_us + 1'000'000, port);
  EXPECT_EQ(port.sent.size(), 0u) << "no retry after an abort, and no abort back";
  EXPECT_EQ(sdo.counters().aborts, 1u);
}

TEST_F(Cia402SdoClient, TimeoutSendsAnAbortAndRetriesABoundedNumberOfTimes) {
  ASSERT_TRUE(sdo.upload(0x6075, 0x00));
  const hal::CanFrame request = step_one();
  // Not yet: 49 ms.
  now_us += 49'000;
  port.sent.clear();
  sdo.step(now_us, port);
  EXPECT_EQ(port.sent.size(), 0u);
  for (int retry = 1; retry <= 2; ++retry) {
    now_us += 1'000;
    port.sent.clear();
    sdo.step(now_us, port);
    ASSERT_EQ(port.sent.size(), 2u) << retry;
    EXPECT_EQ(port.sent[0], frame(0x603, {0x80, 0x75, 0x60, 0x00, 0x00, 0x00, 0x04, 0x05}));
    EXPECT_EQ(port.sent[1], request) << "the same request again";
    EXPECT_EQ(sdo.status(), SdoStatus::kBusy);
    now_us += 49'000;
  }
  now_us += 1'000;
  port.sent.clear();
  sdo.step(now_us, port);
  ASSERT_EQ(port.sent.size(), 1u) << "the abort only";
  EXPECT_EQ(port.sent[0].data[0], 0x80);
  EXPECT_EQ(sdo.status(), SdoStatus::kTimedOut);
  EXPECT_EQ(sdo.abort_code(), 0x0504'0000u);
  EXPECT_EQ(sdo.counters().timeouts, 3u);
}

TEST_F(Cia402SdoClient, ALateAnswerToATimedOutTryServesTheRetry) {
  ASSERT_TRUE(sdo.upload(0x6075, 0x00));
  step_one();
  now_us += 50'000;
  sdo.step(now_us, port);  // abort + retry
  sdo.on_frame(frame(0x583, {0x43, 0x75, 0x60, 0x00, 0xA0, 0x0F, 0x00, 0x00}));
  ASSERT_EQ(sdo.status(), SdoStatus::kDone);
  EXPECT_EQ(sdo.value(), 4000u);
}

TEST_F(Cia402SdoClient, ARequestThePortRefusedIsSentNextStepAndTimedFromThen) {
  ASSERT_TRUE(sdo.upload(0x6075, 0x00));
  port.fail_sends = true;
  sdo.step(now_us, port);
  EXPECT_EQ(sdo.counters().send_failures, 1u);
  port.fail_sends = false;
  now_us += 100'000;
  step_one();
  now_us += 40'000;
  port.sent.clear();
  sdo.step(now_us, port);
  EXPECT_EQ(port.sent.size(), 0u) << "the timeout runs from the send";
  EXPECT_EQ(sdo.status(), SdoStatus::kBusy);
}

}  // namespace
}  // namespace sb::fw::cia402
