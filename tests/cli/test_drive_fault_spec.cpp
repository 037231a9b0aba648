// The --drive-fault parser of `hil run --drives cia402`: what it accepts and what it rejects.
#include <gtest/gtest.h>

#include <stdexcept>

#include "tools/cli/drive_fault_spec.hpp"

namespace {

using sb::cli::parse_drive_fault_spec;
using Kind = sb::sim::hil::DriveFaultSpec::Kind;

TEST(DriveFaultSpec, FaultWithAndWithoutCode) {
  const auto f = parse_drive_fault_spec("2:1:fault@6.5");
  EXPECT_EQ(f.strut, 2);
  EXPECT_EQ(f.drive, 1);
  EXPECT_EQ(f.kind, Kind::kFault);
  EXPECT_DOUBLE_EQ(f.at_s, 6.5);
  EXPECT_EQ(f.code, 0x2310);
  EXPECT_EQ(parse_drive_fault_spec("5:3:fault=0x7500@0").code, 0x7500);
}

TEST(DriveFaultSpec, HeartbeatLostForGoodOrForAWhile) {
  const auto forever = parse_drive_fault_spec("4:0:heartbeat@14");
  EXPECT_EQ(forever.kind, Kind::kHeartbeatLost);
  EXPECT_LT(forever.until_s, 0.0);
  const auto gap = parse_drive_fault_spec("4:0:heartbeat@14-17");
  EXPECT_DOUBLE_EQ(gap.at_s, 14.0);
  EXPECT_DOUBLE_EQ(gap.until_s, 17.0);
}

TEST(DriveFaultSpec, EmcySdoAbortAndBootFault) {
  const auto e = parse_drive_fault_spec("3:2:emcy@10");
  EXPECT_EQ(e.kind, Kind::kEmcy);
  EXPECT_EQ(e.code, 0x4210);
  EXPECT_LT(e.until_s, 0.0);
  EXPECT_DOUBLE_EQ(parse_drive_fault_spec("3:2:emcy=0x8110@10-11.5").until_s, 11.5);
  const auto a = parse_drive_fault_spec("1:3:sdo-abort=0x6081");
  EXPECT_EQ(a.kind, Kind::kSdoAbort);
  EXPECT_EQ(a.object, 0x6081);
  const auto b = parse_drive_fault_spec("0:0:boot-fault");
  EXPECT_EQ(b.kind, Kind::kBootFault);
  EXPECT_EQ(parse_drive_fault_spec("0:0:boot-fault=0x5000").code, 0x5000);
}

TEST(DriveFaultSpec, RejectsWhatIsNotTheForm) {
  for (const char* bad : {"",
                          "2",
                          "2:1",
                          "2:1:",
                          "6:0:fault@1",
                          "0:4:fault@1",
                          "-1:0:fault@1",
                          "0:0:fault",
                          "0:0:fault@",
                          "0:0:fault@-1",
                          "0:0:fault=@1",
                          "0:0:fault=0x10000@1",
                          "0:0:heartbeat=1@2",
                          "0:0:heartbeat@5-5",
                          "0:0:heartbeat@5-4",
                          "0:0:fault@5-6",
                          "0:0:emcy@5-4",
                          "0:0:sdo-abort",
                          "0:0:sdo-abort=0x6081@1",
                          "0:0:boot-fault@1",
                          "0:0:melt@1",
                          "1.5:0:fault@1",
                          "0:0:emcy@1x"}) {
    EXPECT_THROW(parse_drive_fault_spec(bad), std::runtime_error) << "'" << bad << "'";
  }
}

}  // namespace
