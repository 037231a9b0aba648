#pragma once
// The checkpoint written after every generation (JSON, format "superball-train-checkpoint/1"):
// the options, the populations with their fitness histories, the RNG state, the learning curve
// and the best team seen. Loading it and training on gives bit-identically what an uninterrupted
// run gives: every double is written in its shortest round-tripping form.
#include <filesystem>
#include <string>

#include "tools/train/train_options.hpp"
#include "tools/train/trainer.hpp"

namespace sb::train {

struct Checkpoint {
  TrainOptions options;
  TrainState state;
};

std::string checkpoint_json(const TrainOptions& options, const TrainState& state);
// Throws std::runtime_error ("<source>: <problem>").
Checkpoint parse_checkpoint(const std::string& json_text, const std::string& source);

// Written to a temporary beside `path`, then renamed over it: a crash mid-write keeps the last.
void save_checkpoint(const std::filesystem::path& path, const TrainOptions& options,
                     const TrainState& state);
Checkpoint load_checkpoint(const std::filesystem::path& path);

// Writes text to path through a temporary and a rename. Throws std::runtime_error.
void write_file_atomically(const std::filesystem::path& path, const std::string& text);

}  // namespace sb::train
