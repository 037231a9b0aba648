#include "firmware/drives/can_endcap_sensor_pair.hpp"

#include "firmware/common/freshness.hpp"
#include "firmware/protocol/messages.hpp"

namespace sb::fw {

CanEndcapSensorPair::CanEndcapSensorPair(int strut, const hal::Clock& clock,
                                         std::uint32_t stale_after_us)
    : strut_(strut),
      clock_(clock),
      stale_after_us_(stale_after_us),
      id_(proto::message(proto::MsgId::kEndcapContacts).can_id(strut)) {
  for (Sensor& s : sensors_) s.pair = this;
}

std::array<hal::EndcapSensor*, kEndcapsPerPair> CanEndcapSensorPair::sensor_pointers() {
  return {&sensors_[0], &sensors_[1]};
}

hal::ContactReading CanEndcapSensorPair::Sensor::read() const {
  const bool is_fresh = fresh(stamp_us, pair->clock_.now_us(), pair->stale_after_us_);
  return {in_contact, heard && reported_valid && is_fresh, stamp_us};
}

void CanEndcapSensorPair::on_frame(const hal::CanFrame& frame) {
  if (frame.id != id_) return;
  proto::EndcapContactsMsg msg;
  if (!proto::decode(frame, msg)) {
    ++stats_.rejected_frames;
    return;
  }
  sensors_[0].in_contact = msg.contact_lo;
  sensors_[0].reported_valid = msg.valid_lo;
  sensors_[1].in_contact = msg.contact_hi;
  sensors_[1].reported_valid = msg.valid_hi;
  for (Sensor& s : sensors_) {
    s.heard = true;
    s.stamp_us = frame.timestamp_us;  // the port's receive stamp
  }
  sequence_ = msg.sequence;
  ++stats_.frames;
}

}  // namespace sb::fw
