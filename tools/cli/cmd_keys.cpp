// superball keys generate | id | rotate: the robot's signing keys (policies/pool_signing.hpp).
//
// Rotation: `keys rotate --old OLD --new NEW --serial N --out key.sbkr` writes a key record that
// introduces NEW's public key, signed by OLD (the key the boards have compiled in). A board takes
// it into its store as its second key (fw::store_key_record); pools signed by NEW are accepted
// from then on, and firmware built with SUPERBALL_ROBOT_PUBLIC_KEY=NEW/public.key completes it.
#include <cstdio>
#include <memory>
#include <stdexcept>
#include <string>

#include "policies/pool_signing.hpp"
#include "tools/cli/commands.hpp"

namespace sb::cli {
namespace {

struct RotateArgs {
  std::string old_dir;
  std::string new_key;
  std::uint32_t serial = 1;
  std::string out;
  bool replace = false;
};

void run_generate(const std::string& dir) {
  const policies::KeyPair pair = policies::generate_key_pair(dir);
  std::printf("key %s: %s/%s, %s/%s (mode 0600: keep it secret)\n",
              policies::key_id_hex(pair.public_key).c_str(), dir.c_str(),
              policies::kPublicKeyFileName, dir.c_str(), policies::kSecretKeyFileName);
}

void run_rotate(const RotateArgs& a) {
  const policies::KeyPair signer = policies::read_key_pair(a.old_dir);
  const hal::PublicKey next = policies::read_public_key(a.new_key);
  if (next == signer.public_key) throw std::runtime_error("--new is the same key as --old");
  policies::write_binary_file(a.out, policies::make_key_record(next, a.serial, signer), a.replace);
  std::printf("%s: key record serial %u: key %s, signed by %s\n", a.out.c_str(), a.serial,
              policies::key_id_hex(next).c_str(), policies::key_id_hex(signer.public_key).c_str());
}

}  // namespace

void register_keys_command(CLI::App& app) {
  CLI::App* keys = app.add_subcommand("keys", "Ed25519 keys that sign policy pools");
  keys->require_subcommand(1);

  auto dir = std::make_shared<std::string>();
  CLI::App* g = keys->add_subcommand("generate", "write a new key pair (refuses to overwrite)");
  g->add_option("DIR", *dir, "directory for public.key and secret.key")->required();
  g->callback([dir] { run_generate(*dir); });

  auto key = std::make_shared<std::string>();
  CLI::App* id = keys->add_subcommand("id", "print a public key's id (as records carry it)");
  id->add_option("KEY", *key, "public key file or key directory")->required();
  id->callback([key] {
    std::printf("%s\n", policies::key_id_hex(policies::read_public_key(*key)).c_str());
  });

  auto rot = std::make_shared<RotateArgs>();
  CLI::App* r = keys->add_subcommand(
      "rotate", "a key record introducing a new key, signed by the old one the boards trust");
  r->add_option("--old", rot->old_dir, "key directory of the current robot key")->required();
  r->add_option("--new", rot->new_key, "the new public key (file or key directory)")->required();
  r->add_option("--serial", rot->serial, "record serial; boards keep only a higher one")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  r->add_option("--out", rot->out, "key record file to write (.sbkr)")->required();
  r->add_flag("--replace", rot->replace, "replace --out if it exists");
  r->callback([rot] { run_rotate(*rot); });
}

}  // namespace sb::cli
