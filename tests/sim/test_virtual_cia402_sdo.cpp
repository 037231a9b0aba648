// The virtual drive's SDO server and object dictionary against CiA 301 §7.2.4.3: the frames of
// expedited and segmented download and upload byte for byte, the toggle bit, and each abort code
// (table 22) the server gives, with the codes written out literally.
#include <gtest/gtest.h>

#include "sim_hal/canopen/sdo_server.hpp"
#include "tests/sim/test_virtual_cia402_harness.hpp"

namespace sb::sim {
namespace {

using testing::DriveBench;
using Bytes = std::vector<std::uint8_t>;

TEST(VirtualCia402Sdo, ExpeditedUploadOfTheDeviceType) {
  DriveBench bench;
  // 0x1000 = 0x0002'0192: ccs 2 request; scs 2, n = 0, e = 1, s = 1 (0x43), value little-endian.
  EXPECT_EQ(bench.sdo({0x40, 0x00, 0x10, 0x00, 0, 0, 0, 0}),
            (Bytes{0x43, 0x00, 0x10, 0x00, 0x92, 0x01, 0x02, 0x00}));
}

TEST(VirtualCia402Sdo, ExpeditedUploadSizesByObjectType) {
  DriveBench bench;
  // u8 error register: n = 3 (0x4F); u16 statusword: n = 2 (0x4B).
  EXPECT_EQ(bench.sdo({0x40, 0x01, 0x10, 0x00, 0, 0, 0, 0}),
            (Bytes{0x4F, 0x01, 0x10, 0x00, 0x00, 0, 0, 0}));
  EXPECT_EQ(bench.sdo({0x40, 0x41, 0x60, 0x00, 0, 0, 0, 0}),
            (Bytes{0x4B, 0x41, 0x60, 0x00, 0x40, 0x02, 0, 0}));
  // Identity: sub 0 = 4 entries, serial number = the node id.
  EXPECT_EQ(bench.sdo({0x40, 0x18, 0x10, 0x00, 0, 0, 0, 0}),
            (Bytes{0x4F, 0x18, 0x10, 0x00, 0x04, 0, 0, 0}));
  EXPECT_EQ(bench.sdo({0x40, 0x18, 0x10, 0x04, 0, 0, 0, 0}),
            (Bytes{0x43, 0x18, 0x10, 0x04, 0x01, 0, 0, 0}));
}

TEST(VirtualCia402Sdo, ExpeditedDownloadThenUpload) {
  DriveBench bench;
  // 0x1017 = 100 ms: ccs 1, n = 2, e = 1, s = 1 (0x2B); answer scs 3 (0x60), data zero.
  EXPECT_EQ(bench.sdo({0x2B, 0x17, 0x10, 0x00, 0x64, 0x00, 0, 0}),
            (Bytes{0x60, 0x17, 0x10, 0x00, 0, 0, 0, 0}));
  EXPECT_EQ(bench.sdo({0x40, 0x17, 0x10, 0x00, 0, 0, 0, 0}),
            (Bytes{0x4B, 0x17, 0x10, 0x00, 0x64, 0x00, 0, 0}));
  // 0x607A = -1000 counts, 4 bytes (0x23).
  EXPECT_EQ(bench.sdo({0x23, 0x7A, 0x60, 0x00, 0x18, 0xFC, 0xFF, 0xFF}),
            (Bytes{0x60, 0x7A, 0x60, 0x00, 0, 0, 0, 0}));
  EXPECT_EQ(bench.sdo({0x40, 0x7A, 0x60, 0x00, 0, 0, 0, 0}),
            (Bytes{0x43, 0x7A, 0x60, 0x00, 0x18, 0xFC, 0xFF, 0xFF}));
}

TEST(VirtualCia402Sdo, ExpeditedDownloadWithoutSizeTakesTheObjectsSize) {
  DriveBench bench;
  // e = 1, s = 0 (0x22): the controlword's two bytes are taken; "shutdown" is obeyed.
  EXPECT_EQ(bench.sdo({0x22, 0x40, 0x60, 0x00, 0x06, 0x00, 0xAA, 0xBB}),
            (Bytes{0x60, 0x40, 0x60, 0x00, 0, 0, 0, 0}));
  EXPECT_EQ(bench.drive.state(), fw::cia402::State::kReadyToSwitchOn);
}

TEST(VirtualCia402Sdo, SegmentedUploadOfTheDeviceName) {
  DriveBench bench;
  // "SUPERball virtual CiA 402 drive": 31 bytes, 4 segments of 7 and one of 3.
  // Initiate: scs 2, e = 0, s = 1 (0x41), bytes 4..7 = the size.
  EXPECT_EQ(bench.sdo({0x40, 0x08, 0x10, 0x00, 0, 0, 0, 0}),
            (Bytes{0x41, 0x08, 0x10, 0x00, 31, 0, 0, 0}));
  // Segments: request ccs 3 with the toggle (0x60, 0x70, ...); answer scs 0 | t | n << 1 | c.
  EXPECT_EQ(bench.sdo({0x60, 0, 0, 0, 0, 0, 0, 0}),
            (Bytes{0x00, 'S', 'U', 'P', 'E', 'R', 'b', 'a'}));
  EXPECT_EQ(bench.sdo({0x70, 0, 0, 0, 0, 0, 0, 0}),
            (Bytes{0x10, 'l', 'l', ' ', 'v', 'i', 'r', 't'}));
  EXPECT_EQ(bench.sdo({0x60, 0, 0, 0, 0, 0, 0, 0}),
            (Bytes{0x00, 'u', 'a', 'l', ' ', 'C', 'i', 'A'}));
  EXPECT_EQ(bench.sdo({0x70, 0, 0, 0, 0, 0, 0, 0}),
            (Bytes{0x10, ' ', '4', '0', '2', ' ', 'd', 'r'}));
  // Last: 3 bytes, n = 4 unused, c = 1: 0x00 | 4 << 1 | 1 = 0x09.
  EXPECT_EQ(bench.sdo({0x60, 0, 0, 0, 0, 0, 0, 0}), (Bytes{0x09, 'i', 'v', 'e', 0, 0, 0, 0}));
  // The transfer is over: a further segment request belongs to no transfer (object 0, 0).
  EXPECT_EQ(bench.sdo({0x70, 0, 0, 0, 0, 0, 0, 0}),
            (Bytes{0x80, 0x00, 0x00, 0x00, 0x01, 0x00, 0x04, 0x05}));
}

TEST(VirtualCia402Sdo, SegmentedDownloadWithSizeIndicated) {
  DriveBench bench;
  // Initiate: ccs 1, e = 0, s = 1 (0x21), size 4; answer 0x60.
  EXPECT_EQ(bench.sdo({0x21, 0x7A, 0x60, 0x00, 0x04, 0, 0, 0}),
            (Bytes{0x60, 0x7A, 0x60, 0x00, 0, 0, 0, 0}));
  // One segment: t = 0, n = 3, c = 1 (0x07); answer scs 1 | t (0x20).
  EXPECT_EQ(bench.sdo({0x07, 0x40, 0xE2, 0x01, 0x00, 0, 0, 0}), (Bytes{0x20, 0, 0, 0, 0, 0, 0, 0}));
  EXPECT_EQ(bench.read_u32(0x607A, 0), 123'456u);
}

TEST(VirtualCia402Sdo, SegmentedDownloadAlternatesTheToggle) {
  DriveBench bench;
  // Size not indicated (0x20); two one-byte segments: t = 0, n = 6 (0x0C), then t = 1, n = 6,
  // c = 1 (0x1D); answers 0x20 then 0x30.
  EXPECT_EQ(bench.sdo({0x20, 0x17, 0x10, 0x00, 0, 0, 0, 0}),
            (Bytes{0x60, 0x17, 0x10, 0x00, 0, 0, 0, 0}));
  EXPECT_EQ(bench.sdo({0x0C, 0xF4, 0, 0, 0, 0, 0, 0}), (Bytes{0x20, 0, 0, 0, 0, 0, 0, 0}));
  EXPECT_EQ(bench.sdo({0x1D, 0x01, 0, 0, 0, 0, 0, 0}), (Bytes{0x30, 0, 0, 0, 0, 0, 0, 0}));
  EXPECT_EQ(bench.read_u32(0x1017, 0), 500u);
}

TEST(VirtualCia402Sdo, AbortToggleNotAlternated) {
  DriveBench bench;
  EXPECT_EQ(bench.sdo({0x20, 0x17, 0x10, 0x00, 0, 0, 0, 0}),
            (Bytes{0x60, 0x17, 0x10, 0x00, 0, 0, 0, 0}));
  EXPECT_EQ(bench.sdo({0x0C, 0xF4, 0, 0, 0, 0, 0, 0}), (Bytes{0x20, 0, 0, 0, 0, 0, 0, 0}));
  EXPECT_EQ(bench.sdo({0x0D, 0x01, 0, 0, 0, 0, 0, 0}),
            (Bytes{0x80, 0x17, 0x10, 0x00, 0x00, 0x00, 0x03, 0x05}));
  EXPECT_EQ(bench.read_u32(0x1017, 0), 0u);  // nothing was written

  // Upload: the first segment request must carry t = 0.
  EXPECT_EQ(bench.sdo({0x40, 0x08, 0x10, 0x00, 0, 0, 0, 0})[0], 0x41);
  EXPECT_EQ(bench.sdo({0x70, 0, 0, 0, 0, 0, 0, 0}),
            (Bytes{0x80, 0x08, 0x10, 0x00, 0x00, 0x00, 0x03, 0x05}));
}

TEST(VirtualCia402Sdo, AbortObjectAndSubIndexDoNotExist) {
  DriveBench bench;
  EXPECT_EQ(bench.read(0x2000, 0), DriveBench::abort(0x2000, 0, 0x06020000));
  EXPECT_EQ(bench.write16(0x2000, 0, 1), DriveBench::abort(0x2000, 0, 0x06020000));
  EXPECT_EQ(bench.read(0x1018, 9), DriveBench::abort(0x1018, 9, 0x06090011));
  EXPECT_EQ(bench.write32(0x607D, 3, 1), DriveBench::abort(0x607D, 3, 0x06090011));
}

TEST(VirtualCia402Sdo, AbortReadOnly) {
  DriveBench bench;
  EXPECT_EQ(bench.write16(0x6041, 0, 0), DriveBench::abort(0x6041, 0, 0x06010002));
  EXPECT_EQ(bench.write32(0x1000, 0, 0), DriveBench::abort(0x1000, 0, 0x06010002));
  EXPECT_EQ(bench.write32(0x6064, 0, 0), DriveBench::abort(0x6064, 0, 0x06010002));
  EXPECT_EQ(bench.write32(0x6502, 0, 0), DriveBench::abort(0x6502, 0, 0x06010002));
  // A segmented download to a read-only object is refused at its initiate.
  EXPECT_EQ(bench.sdo({0x21, 0x08, 0x10, 0x00, 5, 0, 0, 0}),
            DriveBench::abort(0x1008, 0, 0x06010002));
}

TEST(VirtualCia402Sdo, AbortWrongSize) {
  DriveBench bench;
  // 4 bytes into the u16 controlword: too high; 2 bytes into the i32 target: too low.
  EXPECT_EQ(bench.write32(0x6040, 0, 6), DriveBench::abort(0x6040, 0, 0x06070012));
  EXPECT_EQ(bench.write16(0x607A, 0, 6), DriveBench::abort(0x607A, 0, 0x06070013));
  // Segmented with a size that is not the object's.
  EXPECT_EQ(bench.sdo({0x21, 0x7A, 0x60, 0x00, 0x08, 0, 0, 0}),
            DriveBench::abort(0x607A, 0, 0x06070012));
  // Segments that deliver fewer bytes than indicated.
  EXPECT_EQ(bench.sdo({0x21, 0x7A, 0x60, 0x00, 0x04, 0, 0, 0})[0], 0x60);
  EXPECT_EQ(bench.sdo({0x0B, 0x01, 0x02, 0, 0, 0, 0, 0}),  // n = 5, c = 1: 2 bytes
            DriveBench::abort(0x607A, 0, 0x06070010));
}

TEST(VirtualCia402Sdo, AbortValueOutOfRange) {
  VirtualDriveConfig pp_only;
  pp_only.offers_csp = false;
  DriveBench bench(pp_only);
  // 0x6502 says profile position only; 0x6060 = 8 (CSP) and = 3 (profile velocity) refused.
  EXPECT_EQ(bench.read_u32(0x6502, 0), 0x00000001u);
  EXPECT_EQ(bench.write8(0x6060, 0, 8), DriveBench::abort(0x6060, 0, 0x06090030));
  EXPECT_EQ(bench.write8(0x6060, 0, 3), DriveBench::abort(0x6060, 0, 0x06090030));
  EXPECT_EQ(bench.write8(0x6060, 0, 1), DriveBench::ok(0x6060, 0));
  EXPECT_EQ(bench.read(0x6061, 0), (Bytes{0x4F, 0x61, 0x60, 0x00, 0x01, 0, 0, 0}));

  DriveBench csp;
  EXPECT_EQ(csp.read_u32(0x6502, 0), 0x00000081u);
  EXPECT_EQ(csp.write8(0x6060, 0, 8), DriveBench::ok(0x6060, 0));

  // 0x607D: max below min, min above max: 0x0609 0036.
  EXPECT_EQ(csp.write32(0x607D, 2, 1000), DriveBench::ok(0x607D, 2));
  EXPECT_EQ(csp.write32(0x607D, 1, 2000), DriveBench::abort(0x607D, 1, 0x06090036));
  EXPECT_EQ(csp.write32(0x607D, 1, 500), DriveBench::ok(0x607D, 1));
  EXPECT_EQ(csp.write32(0x607D, 2, 400), DriveBench::abort(0x607D, 2, 0x06090036));
  EXPECT_EQ(csp.read_u32(0x607D, 1), 500u);
  EXPECT_EQ(csp.read_u32(0x607D, 2), 1000u);

  // Quick stop options other than 2 and 6, fault reactions other than 0 and 2: not offered.
  EXPECT_EQ(csp.write16(0x605A, 0, 1), DriveBench::abort(0x605A, 0, 0x06090030));
  EXPECT_EQ(csp.write16(0x605A, 0, 5), DriveBench::abort(0x605A, 0, 0x06090030));
  EXPECT_EQ(csp.write16(0x605E, 0, 1), DriveBench::abort(0x605E, 0, 0x06090030));
  EXPECT_EQ(csp.write16(0x605A, 0, 6), DriveBench::ok(0x605A, 0));
  EXPECT_EQ(csp.write16(0x605E, 0, 0), DriveBench::ok(0x605E, 0));
  // A zero speed limit or rated current.
  EXPECT_EQ(csp.write32(0x6080, 0, 0), DriveBench::abort(0x6080, 0, 0x06090032));
  EXPECT_EQ(csp.write32(0x6075, 0, 0), DriveBench::abort(0x6075, 0, 0x06090032));
}

TEST(VirtualCia402Sdo, AbortCommandSpecifierNotValid) {
  DriveBench bench;
  // ccs 5 (block upload) is not offered.
  EXPECT_EQ(bench.sdo({0xA0, 0x00, 0x10, 0x00, 0, 0, 0, 0}),
            DriveBench::abort(0x1000, 0, 0x05040001));
  // A download segment with no download in progress.
  EXPECT_EQ(bench.sdo({0x00, 1, 2, 3, 4, 5, 6, 7}), DriveBench::abort(0, 0, 0x05040001));
}

TEST(VirtualCia402Sdo, ClientAbortEndsTheTransferSilently) {
  DriveBench bench;
  EXPECT_EQ(bench.sdo({0x40, 0x08, 0x10, 0x00, 0, 0, 0, 0})[0], 0x41);
  EXPECT_TRUE(bench.send(testing::frame(0x601, {0x80, 0x08, 0x10, 0x00, 0, 0, 0, 0x08})).empty());
  EXPECT_EQ(bench.sdo({0x60, 0, 0, 0, 0, 0, 0, 0}),
            (Bytes{0x80, 0x00, 0x00, 0x00, 0x01, 0x00, 0x04, 0x05}));
}

TEST(VirtualCia402Sdo, OneTransferAtATimeANewInitiateReplacesTheOld) {
  DriveBench bench;
  EXPECT_EQ(bench.sdo({0x40, 0x08, 0x10, 0x00, 0, 0, 0, 0})[0], 0x41);
  EXPECT_EQ(bench.sdo({0x60, 0, 0, 0, 0, 0, 0, 0})[0], 0x00);
  // The client starts over; the old upload is gone, the new one starts at t = 0.
  EXPECT_EQ(bench.sdo({0x40, 0x08, 0x10, 0x00, 0, 0, 0, 0})[0], 0x41);
  EXPECT_EQ(bench.sdo({0x60, 0, 0, 0, 0, 0, 0, 0}),
            (Bytes{0x00, 'S', 'U', 'P', 'E', 'R', 'b', 'a'}));
}

TEST(VirtualCia402Sdo, AbortTimeoutOfASilentSegmentedTransfer) {
  DriveBench bench;  // sdo_timeout_ms = 1000
  EXPECT_EQ(bench.sdo({0x40, 0x08, 0x10, 0x00, 0, 0, 0, 0})[0], 0x41);
  EXPECT_TRUE(bench.run_ms(1000, 10).empty());
  const std::vector<hal::CanFrame> out = bench.run_ms(10, 10);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0].id, 0x581);
  EXPECT_EQ(testing::bytes_of(out[0]), (Bytes{0x80, 0x08, 0x10, 0x00, 0x00, 0x00, 0x04, 0x05}));
  EXPECT_EQ(bench.drive.stats().sdo_aborts_sent, 1u);
}

TEST(VirtualCia402Sdo, InjectedAbortDuringBringUpOnly) {
  VirtualDriveConfig config;
  config.sdo_abort_on = 0x6081;
  config.sdo_abort_code = 0x08000022;  // cannot store: device state
  DriveBench bench(config);
  EXPECT_EQ(bench.write32(0x6081, 0, 100'000), DriveBench::abort(0x6081, 0, 0x08000022));
  EXPECT_EQ(bench.read(0x6081, 0), DriveBench::abort(0x6081, 0, 0x08000022));
  EXPECT_EQ(bench.write32(0x6080, 0, 9000), DriveBench::ok(0x6080, 0));  // others are served
  bench.nmt(0x01, 1);  // operational: bring-up is over
  EXPECT_EQ(bench.write32(0x6081, 0, 100'000), DriveBench::ok(0x6081, 0));
  EXPECT_EQ(bench.drive.stats().sdo_aborts_sent, 2u);
  EXPECT_EQ(bench.drive.stats().sdo_requests, 4u);
}

TEST(VirtualCia402Sdo, NoSdoWhileStopped) {
  DriveBench bench;
  bench.nmt(0x02, 1);
  EXPECT_TRUE(bench.send(testing::frame(0x601, {0x40, 0x00, 0x10, 0x00, 0, 0, 0, 0})).empty());
  bench.nmt(0x80, 1);
  EXPECT_EQ(bench.read(0x1000, 0)[0], 0x43);
}

// The dictionary's own rules, on a dictionary with a write-only object (the drive has none).
TEST(VirtualCia402Sdo, AbortWriteOnlyFromTheDictionary) {
  ObjectDictionary od;
  od.add({.index = 0x2001, .sub = 0, .size_bytes = 2, .access = OdAccess::kWriteOnly});
  SdoServer server(od, 1000);
  EXPECT_EQ(server.on_request({0x40, 0x01, 0x20, 0x00, 0, 0, 0, 0}, 0),
            (SdoPayload{0x80, 0x01, 0x20, 0x00, 0x01, 0x00, 0x01, 0x06}));
  EXPECT_EQ(server.on_request({0x2B, 0x01, 0x20, 0x00, 0x34, 0x12, 0, 0}, 0),
            (SdoPayload{0x60, 0x01, 0x20, 0x00, 0, 0, 0, 0}));
  EXPECT_EQ(od.get(0x2001, 0), 0x1234u);
}

}  // namespace
}  // namespace sb::sim
