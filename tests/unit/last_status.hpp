#pragma once
// The last status frame a bench board sent, decoded; a test failure when there is none.
#include <gtest/gtest.h>

#include "tests/unit/strut_bench.hpp"

namespace sb::fw::test {

inline proto::StrutStatusMsg last_status(const StrutBench& b) {
  const hal::CanFrame* f =
      b.can.last_sent(proto::message(proto::MsgId::kStrutStatus).can_id(b.node.strut_id()));
  proto::StrutStatusMsg s;
  EXPECT_NE(f, nullptr);
  if (f != nullptr) {
    EXPECT_TRUE(proto::decode(*f, s));
  }
  return s;
}

}  // namespace sb::fw::test
