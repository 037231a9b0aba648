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

}  // namespace

CommandServer::CommandServer(int strut, hal::CanPort& can, hal::PolicyStore& store,
                             const PoolTrust& trust, const RestLengthLimits& limits,
                             const CommandConfig& config)
    : strut_(strut), can_(can), store_(store), trust_(trust), limits_(limits), config_(config) {}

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
      if (proto::decode(frame, msg) && state_ == State::kReceiving && msg.session == session_) {
        cmd_.pool_version = msg.pool_version;
        cmd_.pool_crc32 = msg.pool_crc32;
        have_args_ = true;
        last_rx_us_ = now_us;
      }
      return true;
    }
    case proto::MsgId::kCommandSignature: {
      proto::CommandSignatureMsg msg;
      if (proto::decode(frame, msg) && state_ == State::kReceiving && msg.session == session_ &&
          msg.part < command::kSignatureParts) {
        const std::size_t offset = static_cast<std::size_t>(msg.part) *
                                   static_cast<std::size_t>(proto::kSignaturePartBytes);
        for (std::size_t i = 0; i < msg.data.size() && offset + i < signature_.size(); ++i) {
          signature_[offset + i] = msg.data[i];
        }
        parts_ = static_cast<std::uint16_t>(parts_ | (1u << msg.part));
        last_rx_us_ = now_us;
      }
      return true;
    }
    default:
      return false;
  }
}

void CommandServer::on_begin(const proto::CommandBeginMsg& m, std::uint64_t now_us) {
  if ((m.targets & (1u << strut_)) == 0) return;
  const auto cmd = static_cast<Command>(m.command);
  if (cmd == Command::kQueryCounter) {
    reply(m.session, cmd, Result::kCounter, 0, store_.command_counter());
    return;
  }
  if (!command::is_signed(cmd)) {
    reply(m.session, cmd, Result::kBadCommand, 0, m.counter);
    return;
  }
  if (busy() && m.session != session_) {
    ++stats_.busy;
    reply(m.session, cmd, Result::kBusy, static_cast<std::uint8_t>(session_), m.counter);
    return;
  }
  if (state_ == State::kExecuting) return;  // the holder's command is being carried out
  // A new command, or the holder starting its own over.
  state_ = State::kReceiving;
  session_ = m.session;
  cmd_ = command::SignedCommand{.command = cmd,
                                .targets = m.targets,
                                .session = static_cast<std::uint8_t>(m.session),
                                .counter = m.counter};
  have_args_ = false;
  parts_ = 0;
  signature_.fill(0);
  last_rx_us_ = now_us;
}

bool CommandServer::complete() const {
  return state_ == State::kReceiving && have_args_ && parts_ == kAllParts;
}

CommandEffect CommandServer::step(std::uint64_t now_us, bool holding, bool estop_asserted,
                                  std::uint32_t estop_events) {
  if (state_ == State::kExecuting) return worker_->idle() ? finish() : CommandEffect::kNone;
  if (complete()) {
    if (!worker_->idle()) return CommandEffect::kNone;  // the upload's write: next cycle
    job_cmd_ = cmd_;
    job_signature_ = signature_;
    job_holding_ = holding;
    job_estop_asserted_ = estop_asserted;
    job_estop_events_ = estop_events;
    if (!worker_->start(job_)) return CommandEffect::kNone;
    state_ = State::kExecuting;
    return worker_->idle() ? finish() : CommandEffect::kNone;  // an inline worker
  }
  if (state_ == State::kReceiving && older_than(last_rx_us_, now_us, config_.frame_timeout_us)) {
    reply(session_, cmd_.command, Result::kTimeout, 0, cmd_.counter);
    drop();
  }
  return CommandEffect::kNone;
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
  job_reply_counter_ = job_cmd_.counter;
  // A repeat of the command just answered (its reply was lost): the same answer, nothing done.
  if (have_last_ && job_cmd_ == last_) {
    job_result_ = last_result_;
    job_detail_ = last_detail_;
    return;
  }
  const std::uint32_t held = store_.command_counter();
  if (job_cmd_.counter <= held) {
    job_result_ = Result::kReplayed;
    job_reply_counter_ = held;
    return;
  }
  if (job_cmd_.counter - held > command::kMaxCounterStep) {
    job_result_ = Result::kCounterJump;
    job_reply_counter_ = held;
    return;
  }
  if (!signature_ok()) {
    job_result_ = Result::kBadSignature;
    return;
  }
  // Kept before anything is done, so a command refused now (rolling, not held) cannot be
  // replayed once it would be carried out.
  if (!store_.write_command_counter(job_cmd_.counter)) {
    job_result_ = Result::kStoreFailed;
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
  drop();
  reply(job_cmd_.session, job_cmd_.command, job_result_, job_detail_, job_reply_counter_);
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
    case Command::kQueryCounter:
      break;
  }
  return Result::kBadCommand;
}

void CommandServer::reply(int session, Command cmd, Result result, std::uint8_t detail,
                          std::uint32_t counter) {
  stats_.last_result = result;
  stats_.last_command = cmd;
  if (result == Result::kEstopAsserted) ++stats_.clears_refused_estop;
  if (result == Result::kDone) {
    ++stats_.done;
  } else if (result != Result::kCounter && result != Result::kBusy) {
    ++stats_.refused;
  }
  proto::CommandReplyMsg m;
  m.strut = strut_;
  m.session = static_cast<std::uint8_t>(session);
  m.command = static_cast<std::uint8_t>(cmd);
  m.result = static_cast<std::uint8_t>(result);
  m.detail = detail;
  m.counter = counter;
  hal::CanFrame frame;
  if (!proto::encode(m, frame) || can_.send(frame, 0) != hal::CanStatus::kOk) ++stats_.tx_failures;
}

}  // namespace sb::fw
