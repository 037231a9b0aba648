// superball-testkey DIR: the key pair the build signs its test pools with (never a robot's key).
// Like `superball keys generate`, but without the CLI's dependencies, so the build can run it
// before it has built anything else.
#include <cstdio>
#include <exception>

#include "policies/pool_signing.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: superball-testkey DIR\n");
    return 2;
  }
  try {
    sb::policies::generate_key_pair(argv[1]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "superball-testkey: %s\n", e.what());
    return 1;
  }
  return 0;
}
