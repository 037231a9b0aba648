#include "firmware/command/command_server.hpp"

#include <span>

#include "firmware/common/freshness.hpp"
#include "firmware/safety/estop_latch.hpp"
#include "firmware/safety/safety_record.hpp"

namespace sb::fw {

using command::Command;
using command::Result;

namespace {

constexpr std::uint16_t kAllParts =
    static_cast<std::uint16_t>((1u << command::kSignatureParts) - 1u);

// StrutNode's filter takes the host's half of class 9 by one node bit.
static_assert(proto::message(proto::MsgId::kCommandSignature).node_base +
                      proto::message(proto::MsgId::kCommandSignature).node_count <=
                  0x40 &&
              proto::message(proto::MsgId::kCommandReply).node_base >= 0x40);

bool changes_pool(Command c) {
  return c == Command::kActivate || c == Command::kRollBack || c == Command::kBuiltin;
}

// What a reply names of the challenge it answers: enough for the host to tell its attempts apart.
std::uint32_t challenge_tag(std::uint64_t challenge) {
  return static_cast<std::uint32_t>(challenge);
}

}  // namespace

CommandServer::CommandServer(int strut, hal::CanPort& can, hal::PolicyStore& store,
                             const PoolTrust& trust, const RestLengthLimits& limits,
                             const CommandConfig& config, hal::Entropy* entropy)
    : strut_(strut),
      can_(can),
      store_(store),
      trust_(trust),
      limits_(limits),
      config_(config),
      entropy_(entropy) {}

bool CommandServer::on_frame(const hal::CanFrame& frame, std::uint64_t now_us) {
  const proto::MessageDesc* m = proto::find_message(frame.id);
  if (m == nullptr) return false;
  switch (m->key) {
    case proto::MsgId::kCommandBegin: {
      proto::CommandBeginMsg msg;
      if (proto::decode(frame, msg)) on_begin(msg, now_us);
      return true;
    }
    case proto::MsgId::kCommandArgs: {
      proto::CommandArgsMsg msg;
      Session* s = proto::decode(frame, msg) ? receiving(msg.session) : nullptr;
      if (s != nullptr) {
        s->cmd.pool_version = msg.pool_version;
        s->cmd.pool_crc32 = msg.pool_crc32;
        s->have_args = true;
        s->last_rx_us = now_us;
      }
      return true;
    }
    case proto::MsgId::kCommandNonce: {
      proto::CommandNonceMsg msg;
      Session* s = proto::decode(frame, msg) ? receiving(msg.session) : nullptr;
      if (s != nullptr && msg.strut < topo::kRods && (s->cmd.targets & (1u << msg.strut)) != 0) {
        s->cmd.challenges[msg.strut] = msg.challenge;
        s->nonces = static_cast<std::uint8_t>(s->nonces | (1u << msg.strut));
        s->last_rx_us = now_us;
      }
      return true;
    }
    case proto::MsgId::kCommandSignature: {
      proto::CommandSignatureMsg msg;
      Session* s = proto::decode(frame, msg) ? receiving(msg.session) : nullptr;
      if (s != nullptr && msg.part < command::kSignatureParts) {
        const std::size_t offset = static_cast<std::size_t>(msg.part) *
                                   static_cast<std::size_t>(proto::kSignaturePartBytes);
        for (std::size_t i = 0; i < msg.data.size() && offset + i < s->signature.size(); ++i) {
          s->signature[offset + i] = msg.data[i];
        }
        s->parts = static_cast<std::uint16_t>(s->parts | (1u << msg.part));
        s->last_rx_us = now_us;
      }
      return true;
    }
    default:
      return false;
  }
}

CommandServer::Session* CommandServer::receiving(int session) {
  if (session < 0 || session >= proto::kUploadSessions) return nullptr;
  Session& s = sessions_[static_cast<std::size_t>(session)];
  return s.receiving ? &s : nullptr;
}

void CommandServer::on_begin(const proto::CommandBeginMsg& m, std::uint64_t now_us) {
  if ((m.targets & (1u << strut_)) == 0) return;
  if (m.session < 0 || m.session >= proto::kUploadSessions) return;
  const auto cmd = static_cast<Command>(m.command);
  if (cmd == Command::kQueryChallenge) {
    answer_challenge(m.session, now_us);
    return;
  }
  if (!command::is_signed(cmd)) {
    reply(m.session, cmd, Result::kBadCommand, 0, 0);
    return;
  }
  if (m.robot_id != config_.robot_id) {
    reply(m.session, cmd, Result::kWrongRobot, 0, 0);
    return;
  }
  if (executing_ && job_cmd_.session == m.session) return;  // its command is being carried out
  // A new command of this session, or the session starting its own over; the others' stay.
  Session& s = sessions_[static_cast<std::size_t>(m.session)];
  s = Session{};
  s.receiving = true;
  s.cmd = command::SignedCommand{.command = cmd,
                                 .targets = m.targets,
                                 .session = static_cast<std::uint8_t>(m.session),
                                 .robot_id = m.robot_id};
  s.last_rx_us = now_us;
}

bool CommandServer::challenge_live(std::uint64_t now_us) const {
  return challenge_held_ && !older_than(challenge_drawn_us_, now_us, config_.challenge_lifetime_us);
}

void CommandServer::answer_challenge(int session, std::uint64_t now_us) {
  if (!challenge_live(now_us)) {
    std::array<std::uint8_t, command::kChallengeBytes> bytes{};
    challenge_held_ = false;
    if (entropy_ == nullptr || !entropy_->fill(bytes)) {
      reply(session, Command::kQueryChallenge, Result::kNoEntropy, 0, 0);
      return;
    }
    challenge_ = 0;
    for (std::size_t i = 0; i < bytes.size(); ++i) {
      challenge_ |= static_cast<std::uint64_t>(bytes[i]) << (8 * i);
    }
    // 0 names no challenge in a record (a non-target's); a source that yields it is broken.
    if (challenge_ == 0) {
      reply(session, Command::kQueryChallenge, Result::kNoEntropy, 0, 0);
      return;
    }
    challenge_held_ = true;
    challenge_drawn_us_ = now_us;
    ++stats_.challenges_drawn;
  }
  const proto::CommandChallengeMsg m{.strut = strut_,
                                     .challenge = challenge_,
                                     .robot_id = static_cast<std::uint16_t>(config_.robot_id)};
  hal::CanFrame frame;
  if (!proto::encode(m, frame) || can_.send(frame, 0) != hal::CanStatus::kOk) ++stats_.tx_failures;
}

bool CommandServer::complete(const Session& s) {
  return s.receiving && s.have_args && s.parts == kAllParts && s.nonces == s.cmd.targets;
}

bool CommandServer::answered_at_once(Session& s, std::uint64_t now_us) {
  const std::uint64_t mine = s.cmd.challenges[static_cast<std::size_t>(strut_)];
  // A repeat of the command just answered (its reply was lost): the same answer, nothing done.
  if (have_last_ && s.cmd == last_) {
    reply(s.cmd.session, s.cmd.command, last_result_, last_detail_, mine);
    s.receiving = false;
    return true;
  }
  if (!challenge_live(now_us) || mine != challenge_) {
    ++stats_.stale_challenges;
    reply(s.cmd.session, s.cmd.command, Result::kStaleChallenge, 0, mine);
    s.receiving = false;
    return true;
  }
  return false;
}

CommandEffect CommandServer::step(std::uint64_t now_us, bool holding, bool estop_asserted,
                                  std::uint32_t estop_events) {
  if (executing_) return worker_->idle() ? finish() : CommandEffect::kNone;
  for (Session& s : sessions_) {
    if (s.receiving && !complete(s) && older_than(s.last_rx_us, now_us, config_.frame_timeout_us)) {
      reply(s.cmd.session, s.cmd.command, Result::kTimeout, 0,
            s.cmd.challenges[static_cast<std::size_t>(strut_)]);
      s.receiving = false;
    }
  }
  // The complete commands in turn from the session after the last one judged, so that no
  // session's flood keeps another's waiting; one goes to the worker per step.
  for (int k = 0; k < proto::kUploadSessions; ++k) {
    const int i = (next_session_ + k) % proto::kUploadSessions;
    Session& s = sessions_[static_cast<std::size_t>(i)];
    if (!complete(s) || answered_at_once(s, now_us)) continue;
    if (!worker_->idle()) return CommandEffect::kNone;  // the upload's write: next cycle
    job_cmd_ = s.cmd;
    job_signature_ = s.signature;
    job_holding_ = holding;
    job_estop_asserted_ = estop_asserted;
    job_estop_events_ = estop_events;
    if (!worker_->start(job_)) return CommandEffect::kNone;
    s.receiving = false;
    executing_ = true;
    next_session_ = (i + 1) % proto::kUploadSessions;
    return worker_->idle() ? finish() : CommandEffect::kNone;  // an inline worker
  }
  return CommandEffect::kNone;
}

bool CommandServer::busy() const {
  if (executing_) return true;
  for (const Session& s : sessions_) {
    if (s.receiving) return true;
  }
  return false;
}

bool CommandServer::signature_ok() const {
  if (trust_.verifier == nullptr) return false;
  const command::CommandRecord record = command::command_record(job_cmd_);
  const std::span<const std::uint8_t> bytes(record);
  if (trust_.verifier->verify(bytes, job_signature_, trust_.robot_key)) return true;
  return trust_.has_rotated_key &&
         trust_.verifier->verify(bytes, job_signature_, trust_.rotated.key);
}

void CommandServer::execute() {
  job_effect_ = CommandEffect::kNone;
  job_detail_ = 0;
  job_verified_ = signature_ok();
  if (!job_verified_) {
    job_result_ = Result::kBadSignature;
    return;
  }
  if (changes_pool(job_cmd_.command) && !job_holding_) {
    job_result_ = Result::kRolling;
  } else if (job_cmd_.command == Command::kClearFaults && job_estop_asserted_) {
    job_result_ = Result::kEstopAsserted;
  } else {
    job_result_ = carry_out(job_effect_, job_detail_);
  }
  if (job_effect_ == CommandEffect::kPoolChanged) {
    job_boot_ = select_boot_pool(store_, limits_, trust_, scratch_);
  }
  last_ = job_cmd_;
  have_last_ = true;
  last_result_ = job_result_;
  last_detail_ = job_detail_;
}

CommandEffect CommandServer::finish() {
  executing_ = false;
  // Used up by a verified command, whatever it did: refused now (rolling), it cannot be sent
  // again once it would be carried out.
  if (job_verified_) challenge_held_ = false;
  reply(job_cmd_.session, job_cmd_.command, job_result_, job_detail_,
        job_cmd_.challenges[static_cast<std::size_t>(strut_)]);
  return job_effect_;
}

Result CommandServer::activate_checked(int slot, bool match, CommandEffect& effect,
                                       std::uint8_t& detail) {
  PoolRecord record;
  if (read_stored_pool(store_, slot, limits_, trust_, scratch_, record) != PoolError::kOk) {
    return Result::kNotHeld;
  }
  if (match &&
      (record.pool.version != job_cmd_.pool_version || record.pool.crc32 != job_cmd_.pool_crc32)) {
    return Result::kNotHeld;
  }
  if (slot == store_.active_slot()) return Result::kDone;  // already runs it: detail 0
  if (!store_.activate(slot)) return Result::kStoreFailed;
  effect = CommandEffect::kPoolChanged;
  detail = 1;
  return Result::kDone;
}

Result CommandServer::carry_out(CommandEffect& effect, std::uint8_t& detail) {
  switch (job_cmd_.command) {
    case Command::kActivate: {
      for (int slot = 0; slot < hal::kPolicySlots; ++slot) {
        const Result r = activate_checked(slot, true, effect, detail);
        if (r != Result::kNotHeld) return r;
      }
      return Result::kNotHeld;
    }
    case Command::kRollBack: {
      const int previous = store_.previous_slot();
      if (previous >= 0) return activate_checked(previous, false, effect, detail);
      if (store_.active_slot() < 0) return Result::kNotHeld;  // already on the built-in pool
      [[fallthrough]];  // the active slot was the first activated: before it, the built-in pool
    }
    case Command::kBuiltin: {
      if (store_.active_slot() < 0) return Result::kDone;
      if (!store_.activate_builtin()) return Result::kStoreFailed;
      effect = CommandEffect::kPoolChanged;
      detail = 1;
      return Result::kDone;
    }
    case Command::kClearFaults:
      // Released only once a restart would find it released too.
      if (!write_persisted_estop(store_, EstopRecord{.latched = false, .source = kEstopSourceNone}))
        return Result::kStoreFailed;
      effect = CommandEffect::kClearFaults;
      detail = 1;
      return Result::kDone;
    case Command::kNone:
    case Command::kQueryChallenge:
      break;
  }
  return Result::kBadCommand;
}

void CommandServer::reply(int session, Command cmd, Result result, std::uint8_t detail,
                          std::uint64_t challenge) {
  stats_.last_result = result;
  stats_.last_command = cmd;
  if (result == Result::kEstopAsserted) ++stats_.clears_refused_estop;
  if (result == Result::kDone) {
    ++stats_.done;
  } else if (result != Result::kBusy) {
    ++stats_.refused;
  }
  proto::CommandReplyMsg m;
  m.strut = strut_;
  m.session = static_cast<std::uint8_t>(session);
  m.command = static_cast<std::uint8_t>(cmd);
  m.result = static_cast<std::uint8_t>(result);
  m.detail = detail;
  m.challenge_tag = challenge_tag(challenge);
  hal::CanFrame frame;
  if (!proto::encode(m, frame) || can_.send(frame, 0) != hal::CanStatus::kOk) ++stats_.tx_failures;
}

}  // namespace sb::fw
