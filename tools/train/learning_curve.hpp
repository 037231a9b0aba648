#pragma once
// The learning curve as CSV, and PNG plots of it drawn by gnuplot.
#include <filesystem>
#include <string>
#include <vector>

#include "tools/train/trainer.hpp"

namespace sb::train {

// generation,episodes,best_fitness_m,mean_fitness_m,median_fitness_m,best_speed_m_per_min
std::string curve_csv(const std::vector<GenerationStats>& curve);

struct CurveSeries {
  std::filesystem::path csv;  // a curve_csv file
  std::string label;
};

// Writes `script` (kept, so a person can restyle and rerun it) and runs gnuplot on it to draw the
// best team's speed (column best_speed_m_per_min) per generation of every series into png.
// pngcairo when gnuplot has it, png otherwise. Returns an empty string on success, else why not.
std::string plot_speed_curves(const std::vector<CurveSeries>& series,
                              const std::filesystem::path& script, const std::filesystem::path& png,
                              const std::string& title, const std::string& y_label);

}  // namespace sb::train
