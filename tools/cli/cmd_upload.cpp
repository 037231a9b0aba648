// superball upload --bus IFACE POOL [--struts 0,1,...] [--activate --sign-key DIR] [--json]:
// writes a signed pool into the inactive store slot of the addressed boards over CAN
// (tools/upload/upload_client.hpp; the boards' side is firmware/upload/upload_server.hpp). The
// pool file and its signature are checked with the boards' own checks before the first frame;
// the boards are written in parallel; the result is one line per board (ok / aborted and why /
// timed out) and a non-zero exit on any failure. With --activate, and only when every board
// stored it, the pool is activated all or none (tools/cli/command_bus.hpp): a signed command,
// sent only when every board reports holding the exact version and CRC.
#include <chrono>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "firmware/control/pool_trust.hpp"
#include "firmware/upload/upload_server.hpp"
#include "hal/linux/monotonic_clock.hpp"
#include "hal/linux/socketcan_port.hpp"
#include "hal/linux/sodium_signature_verifier.hpp"
#include "policies/generated_key.hpp"
#include "policies/pool_file.hpp"
#include "policies/pool_signing.hpp"
#include "tools/cli/command_bus.hpp"
#include "tools/cli/commands.hpp"
#include "tools/cli/pool_acceptance.hpp"
#include "tools/cli/progress.hpp"
#include "tools/upload/upload_client.hpp"

namespace sb::cli {
namespace {

struct UploadArgs {
  std::string bus;
  std::string pool;
  std::vector<int> struts{0, 1, 2, 3, 4, 5};
  std::string key;       // empty: the robot key compiled into strut-fw
  std::string sign_key;  // --activate: the robot's secret key directory
  bool activate = false;
  int session = fw::proto::kHostNode;
  int robot_id = upload::kAnyRobot;  // --activate
  int retries = 2;
  bool json = false;
  bool quiet = false;
};

// Aborts another attempt may cure: a frame lost or mangled on the bus, a host that fell silent.
bool worth_retrying(const upload::BoardResult& r) {
  using fw::upload::AbortReason;
  if (r.outcome == upload::BoardOutcome::kTimedOut) return true;
  return r.outcome == upload::BoardOutcome::kAborted &&
         (r.reason == AbortReason::kCrcMismatch || r.reason == AbortReason::kBadSequence ||
          r.reason == AbortReason::kTimeout);
}

// The record the boards will keep, refused here exactly as a board would refuse it.
std::vector<std::uint8_t> checked_record(const UploadArgs& a, policies::PoolFile& file) {
  file = policies::read_pool_file(a.pool);
  const hal::SodiumSignatureVerifier verifier;
  fw::PoolTrust trust;
  trust.verifier = &verifier;
  trust.robot_key = a.key.empty() ? policies::kRobotPublicKey : policies::read_public_key(a.key);
  return record_a_board_accepts(file, trust, a.pool + ": refused before upload");
}

void send_all(hal::SocketCanPort& port, const std::vector<hal::CanFrame>& frames,
              const std::string& bus) {
  // A block is at most 16 frames; 20 ms covers a full transmit queue on a loaded bus.
  const hal::CanBatchResult r = port.send_batch(frames, 20'000);
  if (r.status == hal::CanStatus::kDown) throw std::runtime_error(bus + ": interface went down");
  // Frames that did not fit are not resent here: the client's timeouts repeat the stage.
}

std::vector<upload::BoardResult> upload_once(hal::SocketCanPort& port, const UploadArgs& a,
                                             const std::vector<std::uint8_t>& record,
                                             const std::vector<int>& struts, Progress& progress,
                                             std::uint64_t& frames_sent) {
  upload::UploadClient client(record, struts, upload::UploadClientConfig{.session = a.session});
  send_all(port, client.start(hal::monotonic_now_us()), a.bus);
  while (!client.done()) {
    hal::CanFrame f;
    hal::CanStatus st;
    while ((st = port.poll(f)) == hal::CanStatus::kOk) {
      send_all(port, client.on_frame(f, hal::monotonic_now_us()), a.bus);
    }
    if (st == hal::CanStatus::kDown) throw std::runtime_error(a.bus + ": interface went down");
    send_all(port, client.poll(hal::monotonic_now_us()), a.bus);
    if (progress.due()) {
      progress.update(client.progress(), std::to_string(client.frame_count()) + " frames x " +
                                             std::to_string(struts.size()) + " boards");
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  frames_sent += client.frames_sent();
  return client.results();
}

void run_upload(const UploadArgs& a) {
  for (int s : a.struts) {
    if (s < 0 || s >= 6)
      throw std::runtime_error("--struts: " + std::to_string(s) + " is no strut");
  }
  if (a.activate && a.sign_key.empty()) {
    throw std::runtime_error("--activate needs --sign-key DIR (the robot's secret key)");
  }
  policies::PoolFile file;
  const std::vector<std::uint8_t> record = checked_record(a, file);
  std::optional<policies::KeyPair> sign_key;
  if (a.activate) sign_key = policies::read_key_pair(a.sign_key);

  hal::SocketCanOpenResult opened = open_command_port(a.bus);
  hal::SocketCanPort& port = *opened.port;

  Progress progress("upload", !a.quiet && !a.json);
  const auto t0 = std::chrono::steady_clock::now();
  std::uint64_t frames_sent = 0;
  std::vector<upload::BoardResult> results =
      upload_once(port, a, record, a.struts, progress, frames_sent);
  for (int attempt = 0; attempt < a.retries; ++attempt) {
    std::vector<int> again;
    for (const upload::BoardResult& r : results) {
      if (worth_retrying(r)) again.push_back(r.strut);
    }
    if (again.empty()) break;
    const std::vector<upload::BoardResult> retried =
        upload_once(port, a, record, again, progress, frames_sent);
    for (const upload::BoardResult& r : retried) {
      for (upload::BoardResult& old : results) {
        if (old.strut == r.strut)
          old = upload::BoardResult{r.strut,  r.outcome,   r.reason,
                                    r.detail, r.last_good, old.retries + r.retries + 1};
      }
    }
  }
  const double elapsed_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  bool ok = true;
  for (const upload::BoardResult& r : results) ok = ok && r.outcome == upload::BoardOutcome::kOk;
  progress.finish(ok ? "stored on every board" : "failed");
  // All or none: not even asked unless every board stored it.
  std::optional<ActivationReport> activation;
  double activate_s = 0.0;
  if (a.activate && ok) {
    const auto t1 = std::chrono::steady_clock::now();
    SocketHostBus bus(port, a.bus);
    activation = upload::activate_all_or_none(
        bus, file.pool.version, file.pool.crc32, a.struts, signer_of(*sign_key),
        upload::CommandClientConfig{.session = a.session, .robot_id = a.robot_id});
    activate_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
    ok = activation->ok;
  }
  if (a.json) {
    nlohmann::json j;
    j["pool"] = a.pool;
    j["version"] = file.pool.version;
    j["crc32"] = file.pool.crc32;
    j["record_bytes"] = record.size();
    j["data_frames"] = fw::upload_frames_for(record.size());
    j["frames_sent"] = frames_sent;
    j["elapsed_s"] = elapsed_s;
    j["ok"] = ok;
    nlohmann::json boards = nlohmann::json::array();
    for (const upload::BoardResult& r : results) {
      boards.push_back({{"strut", r.strut},
                        {"outcome", upload::to_string(r.outcome)},
                        {"reason", fw::upload::to_string(r.reason)},
                        {"detail", r.detail},
                        {"frames_confirmed", r.last_good},
                        {"retries", r.retries},
                        {"text", upload::describe(r)}});
    }
    j["boards"] = boards;
    if (a.activate) {
      nlohmann::json act{{"attempted", activation.has_value()}, {"elapsed_s", activate_s}};
      if (activation) {
        act["ok"] = activation->ok;
        act["rolled_back"] = activation->rolled_back;
        act["robot_id"] = activation->robot_id;
        nlohmann::json list = nlohmann::json::array();
        for (const ActivationBoard& b : activation->boards) {
          list.push_back({{"strut", b.strut}, {"ok", b.ok}, {"text", b.text}});
        }
        act["boards"] = list;
      } else {
        act["ok"] = false;
        act["why"] = "not every board stored the pool";
      }
      j["activation"] = act;
    }
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    std::printf(
        "%s: pool version %u, crc32 0x%08x, %zu bytes in %d frames, %llu frames sent, "
        "%.2f s\n",
        a.pool.c_str(), file.pool.version, file.pool.crc32, record.size(),
        fw::upload_frames_for(record.size()), static_cast<unsigned long long>(frames_sent),
        elapsed_s);
    for (const upload::BoardResult& r : results) {
      std::printf("strut %d: %s\n", r.strut, upload::describe(r).c_str());
    }
    if (activation) {
      print_activation(*activation, false);
    } else if (a.activate) {
      std::printf("activation: not sent: not every board stored the pool; nobody switched\n");
    }
  }
  if (!ok) set_exit_code(1);
}

}  // namespace

void register_upload_command(CLI::App& app) {
  auto args = std::make_shared<UploadArgs>();
  CLI::App* c = app.add_subcommand(
      "upload", "write a signed pool into the boards' inactive store slot over CAN");
  c->add_option("POOL", args->pool, "signed pool file (JSON)")
      ->required()
      ->check(CLI::ExistingFile);
  c->add_option("--bus", args->bus, "CAN interface (can0, vcan0)")->required();
  c->add_option("--struts", args->struts, "boards to write (default: all six)")
      ->delimiter(',')
      ->check(CLI::Range(0, 5));
  c->add_option("--key", args->key,
                "robot public key the boards trust (file or key directory; default: the one "
                "compiled into strut-fw)");
  c->add_option("--session", args->session, "this host's node id on the bus")
      ->check(CLI::Range(0, fw::proto::kUploadSessions - 1));
  add_robot_id_option(c, args->robot_id);
  c->add_option("--retries", args->retries,
                "new attempts for boards that timed out or lost frames (default 2)")
      ->check(CLI::Range(0, 10));
  c->add_flag("--activate", args->activate,
              "then run it on every board, all or none (needs --sign-key)");
  c->add_option("--sign-key", args->sign_key,
                "key directory with the robot's secret key, to sign the activation")
      ->check(CLI::ExistingDirectory);
  c->add_flag("--json", args->json, "print the result as JSON");
  c->add_flag("--quiet", args->quiet, "no progress bar");
  c->callback([args] { run_upload(*args); });
}

}  // namespace sb::cli
