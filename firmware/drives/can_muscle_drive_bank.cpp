#include "firmware/drives/can_muscle_drive_bank.hpp"

namespace sb::fw {

static_assert(proto::kMusclesPerFrame == topo::kMusclesPerStrut,
              "one setpoint frame carries exactly one strut's muscles");

CanMuscleDriveBank::CanMuscleDriveBank(int strut, const hal::Clock& clock,
                                       std::uint32_t stale_after_us)
    : strut_(strut),
      clock_(clock),
      stale_after_us_(stale_after_us),
      rest_length_id_(proto::message(proto::MsgId::kMuscleRestLength).can_id(strut)),
      tension_id_(proto::message(proto::MsgId::kMuscleTension).can_id(strut)) {
  for (Drive& d : drives_) d.bank = this;
}

std::array<hal::MuscleDrive*, topo::kMusclesPerStrut> CanMuscleDriveBank::drive_pointers() {
  std::array<hal::MuscleDrive*, topo::kMusclesPerStrut> out{};
  for (int k = 0; k < topo::kMusclesPerStrut; ++k) out[k] = &drives_[k];
  return out;
}

void CanMuscleDriveBank::Drive::command_rest_length(float target_m_in) {
  target_m = target_m_in;
  has_target = true;
}

hal::MuscleFeedback CanMuscleDriveBank::Drive::feedback() const {
  hal::MuscleFeedback fb;
  fb.rest_length_m = rest_length_m;
  fb.tension_N = tension_N;
  // The bus carries neither the cable's geometric length nor a stall flag.
  fb.stamp_us = stamp_us;
  fb.valid = heard && fresh(stamp_us, bank->clock_.now_us(), bank->stale_after_us_);
  return fb;
}

void CanMuscleDriveBank::on_frame(const hal::CanFrame& frame) {
  if (frame.id == rest_length_id_) {
    proto::MuscleRestLengthMsg msg;
    if (!proto::decode(frame, msg)) {
      ++stats_.rejected_frames;
      return;
    }
    // Aged from the port's receive stamp, as StrutNode ages every frame.
    for (int k = 0; k < topo::kMusclesPerStrut; ++k) {
      drives_[k].rest_length_m = msg.rest_length_m[k];
      drives_[k].heard = true;
      drives_[k].stamp_us = frame.timestamp_us;
    }
    ++stats_.rest_length_frames;
  } else if (frame.id == tension_id_) {
    proto::MuscleTensionMsg msg;
    if (!proto::decode(frame, msg)) {
      ++stats_.rejected_frames;
      return;
    }
    // Tension comes at a lower rate and says nothing about where the cable is, so it neither
    // validates a drive nor refreshes its stamp.
    for (int k = 0; k < topo::kMusclesPerStrut; ++k) drives_[k].tension_N = msg.tension_N[k];
    ++stats_.tension_frames;
  }
}

bool CanMuscleDriveBank::setpoint_frame(hal::CanFrame& out) const {
  proto::MuscleSetpointMsg msg;
  msg.strut = strut_;
  for (int k = 0; k < topo::kMusclesPerStrut; ++k) {
    const Drive& d = drives_[k];
    if (d.has_target) {
      msg.rest_length_m[k] = d.target_m;
    } else if (d.feedback().valid && hal::within_travel(d.rest_length_m)) {
      // Never commanded: stay where you are. Never a reported length outside the travel (a
      // drive booting there, a forged frame), which would be a setpoint no drive can reach.
      msg.rest_length_m[k] = d.rest_length_m;
    } else {
      return false;
    }
  }
  return proto::encode(msg, out);
}

FlushResult CanMuscleDriveBank::flush(hal::CanPort& port) {
  hal::CanFrame frame;
  if (!setpoint_frame(frame)) {
    ++stats_.not_ready;
    return FlushResult::kNotReady;
  }
  // Never wait: a late setpoint is worth less than an on-time next cycle.
  if (port.send(frame, 0) != hal::CanStatus::kOk) {
    ++stats_.send_failures;
    return FlushResult::kSendFailed;
  }
  ++stats_.setpoints_sent;
  return FlushResult::kSent;
}

}  // namespace sb::fw
