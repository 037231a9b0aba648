#pragma once
// The board's side of the signed commands (frames in protocol/message_table.hpp, class 9; the
// rules in docs/ARCHITECTURE.md, "Signed commands"):
//
//   host                                  board
//   command_begin(query_challenge)     -> command_challenge(challenge, robot id): a random
//                                         challenge, drawn when none is live
//   command_begin(command, targets,    -> an addressed board of that robot collects the command:
//     robot id), command_args,            arguments, every target's challenge and the ten
//     command_nonce per target,           signature parts, in any order
//     command_signature parts 0..9
//                                      -> once complete: this board's challenge must be its live
//                                         one, the Ed25519 signature of the record must verify;
//                                         then the challenge is used up and the command carried
//                                         out; command_reply(result)
//
// A challenge is drawn from hal::Entropy, lives challenge_lifetime_us and answers one verified
// command: a recorded command names a challenge that is gone (also after a reboot, which keeps
// none), so it is refused as stale without any state kept in the store. Only a verified command
// uses a challenge up, so nothing a node without the key sends can take the key holder's.
//
// Each of the 16 host sessions has its own receive buffer, so no session (a forger's too) can keep
// another's command from completing; complete commands are judged one at a time, in turn. The
// signature check, the store writes and the new boot-pool choice run on the background worker,
// never in the control step.
#include <array>
#include <cstdint>

#include "firmware/command/command_codes.hpp"
#include "firmware/command/signed_command.hpp"
#include "firmware/config.hpp"
#include "firmware/control/pool_trust.hpp"
#include "firmware/protocol/messages.hpp"
#include "hal/background_worker.hpp"
#include "hal/can_port.hpp"
#include "hal/entropy.hpp"
#include "hal/policy_store.hpp"

namespace sb::fw {

// What a carried-out command asks of the node.
enum class CommandEffect : std::uint8_t { kNone, kPoolChanged, kClearFaults };

struct CommandStats {
  std::uint32_t done = 0;
  std::uint32_t refused = 0;  // every reply other than done and busy
  std::uint32_t challenges_drawn = 0;
  std::uint32_t stale_challenges = 0;      // commands naming a challenge this board does not hold
  std::uint32_t clears_refused_estop = 0;  // clear faults refused while a stop source asserted
  std::uint32_t tx_failures = 0;
  command::Result last_result = command::Result::kNone;
  command::Command last_command = command::Command::kNone;
};

class CommandServer {
 public:
  // `trust` is the board's (StrutNode::pool_trust()): the keys a command is checked against.
  // Without `entropy` the board draws no challenge and so takes no signed command.
  CommandServer(int strut, hal::CanPort& can, hal::PolicyStore& store, const PoolTrust& trust,
                const RestLengthLimits& limits, const CommandConfig& config, hal::Entropy* entropy);

  // Handles a command_begin / args / nonce / signature frame; false for any other frame.
  bool on_frame(const hal::CanFrame& frame, std::uint64_t now_us);

  // Once per control cycle: a complete command is handed to the worker and, once the worker is
  // done, answered; a stalled one is timed out. `holding`: no muscle is driven, so the pool may
  // change (judged when the command is handed over). `estop_asserted`: a stop source's frame was
  // heard within its timeout, so a clear faults is refused (judged likewise). `estop_events`:
  // the e-stop frames heard so far (EstopLatch::events()), kept with a clear for the node to
  // tell whether one came while it was carried out.
  CommandEffect step(std::uint64_t now_us, bool holding, bool estop_asserted,
                     std::uint32_t estop_events = 0);

  // After kClearFaults: the e-stop frames heard when the clear was judged.
  std::uint32_t clear_judged_events() const { return job_estop_events_; }

  // After kPoolChanged: what the board runs now, chosen as a boot would choose it.
  const BootPool& boot_pool() const { return job_boot_; }

  // Where the checks and writes run (default: inline, in step()). Shared with the upload, so
  // that one job at a time touches the store.
  void set_worker(hal::BackgroundWorker& worker) { worker_ = &worker; }

  // A command is being received or carried out.
  bool busy() const;
  const CommandStats& stats() const { return stats_; }

 private:
  // What one host session has sent of its command so far.
  struct Session {
    bool receiving = false;
    command::SignedCommand cmd{};
    bool have_args = false;
    std::uint8_t nonces = 0;  // bit r: strut r's challenge arrived
    std::uint16_t parts = 0;  // bit k: signature part k arrived
    hal::Signature signature{};
    std::uint64_t last_rx_us = 0;
  };

  struct Job final : hal::BackgroundJob {
    explicit Job(CommandServer& s) : server(s) {}
    void run() override { server.execute(); }
    CommandServer& server;
  };

  void on_begin(const proto::CommandBeginMsg& m, std::uint64_t now_us);
  Session* receiving(int session);
  void answer_challenge(int session, std::uint64_t now_us);
  bool challenge_live(std::uint64_t now_us) const;
  static bool complete(const Session& s);
  // In the control step, before the worker: a repeat of the last command, or a stale challenge.
  bool answered_at_once(Session& s, std::uint64_t now_us);
  // On the worker: every check and store write of job_cmd_; results in the job_ fields.
  void execute();
  CommandEffect finish();
  // The command itself, once its signature verified.
  command::Result carry_out(CommandEffect& effect, std::uint8_t& detail);
  // Activates `slot` when its record passes the boot checks (and matches, for activate).
  command::Result activate_checked(int slot, bool match, CommandEffect& effect,
                                   std::uint8_t& detail);
  bool signature_ok() const;
  void reply(int session, command::Command cmd, command::Result result, std::uint8_t detail,
             std::uint64_t challenge);

  int strut_;
  hal::CanPort& can_;
  hal::PolicyStore& store_;
  const PoolTrust& trust_;
  RestLengthLimits limits_;
  CommandConfig config_;
  hal::Entropy* entropy_;

  // This board's challenge: live from challenge_drawn_us_ for the configured lifetime, until a
  // verified command uses it up. Control-step state only.
  std::uint64_t challenge_ = 0;
  bool challenge_held_ = false;
  std::uint64_t challenge_drawn_us_ = 0;

  std::array<Session, proto::kUploadSessions> sessions_{};
  int next_session_ = 0;    // where the next step starts looking for a complete command
  bool executing_ = false;  // job_cmd_ is with the worker
  // The last command whose signature verified, for a repeat (its challenge is used up).
  command::SignedCommand last_{};
  bool have_last_ = false;
  command::Result last_result_ = command::Result::kNone;
  std::uint8_t last_detail_ = 0;
  std::array<std::uint8_t, hal::kPolicySlotBytes> scratch_{};
  CommandStats stats_{};
  hal::BackgroundWorker* worker_ = &hal::inline_worker();
  Job job_{*this};
  // The job's input (a copy: frames may arrive while it runs) and its results.
  command::SignedCommand job_cmd_{};
  hal::Signature job_signature_{};
  bool job_holding_ = false;
  bool job_estop_asserted_ = false;
  std::uint32_t job_estop_events_ = 0;
  command::Result job_result_ = command::Result::kNone;
  std::uint8_t job_detail_ = 0;
  bool job_verified_ = false;
  CommandEffect job_effect_ = CommandEffect::kNone;
  BootPool job_boot_{};
};

}  // namespace sb::fw
