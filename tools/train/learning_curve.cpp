#include "tools/train/learning_curve.hpp"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace sb::train {
namespace {

// gnuplot single-quoted string: only ' needs escaping (doubled).
std::string quoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

// Shell single-quoted word.
std::string shell_word(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

}  // namespace

std::string curve_csv(const std::vector<GenerationStats>& curve) {
  std::ostringstream out;
  out << "generation,episodes,best_fitness_m,mean_fitness_m,median_fitness_m,"
         "best_speed_m_per_min\n";
  for (const GenerationStats& g : curve) {
    char line[256];
    std::snprintf(line, sizeof line, "%d,%lld,%.6f,%.6f,%.6f,%.6f\n", g.generation,
                  static_cast<long long>(g.episodes), g.best_fitness_m, g.mean_fitness_m,
                  g.median_fitness_m, g.best_speed_m_per_min);
    out << line;
  }
  return out.str();
}

std::string plot_speed_curves(const std::vector<CurveSeries>& series,
                              const std::filesystem::path& script, const std::filesystem::path& png,
                              const std::string& title, const std::string& y_label) {
  // Whole generations only on the x axis, about ten ticks.
  int rows = 0;
  for (const CurveSeries& c : series) {
    std::ifstream in(c.csv);
    int n = -1;  // the header
    for (std::string line; std::getline(in, line);) ++n;
    rows = std::max(rows, n);
  }
  const int xtic = std::max(1, (rows + 9) / 10);
  std::ostringstream gp;
  gp << "# Drawn by superball train; rerun with: gnuplot " << script.filename().string() << "\n"
     << "if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) {\n"
     << "  set terminal pngcairo size 900,600 enhanced font ',11'\n"
     << "} else {\n"
     << "  set terminal png size 900,600\n"
     << "}\n"
     << "set output " << quoted(png.string()) << "\n"
     << "set datafile separator ','\n"
     << "set key top left\n"
     << "set grid\n"
     << "set xtics " << xtic << "\n"
     << "set title " << quoted(title) << "\n"
     << "set xlabel 'generation'\n"
     << "set ylabel " << quoted(y_label) << "\n"
     << "plot ";
  for (std::size_t i = 0; i < series.size(); ++i) {
    gp << (i ? ", \\\n     " : "") << quoted(series[i].csv.string())
       << " using 1:6 skip 1 with linespoints lw 2 title " << quoted(series[i].label);
  }
  gp << "\n";
  {
    std::ofstream out(script, std::ios::trunc);
    out << gp.str();
    if (!out) return "cannot write " + script.string();
  }
  const std::string command = "gnuplot " + shell_word(script.string()) + " 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) return "cannot start gnuplot";
  std::string output;
  char buffer[256];
  while (std::fgets(buffer, sizeof buffer, pipe)) output += buffer;
  const int status = pclose(pipe);
  if (status != 0) {
    while (!output.empty() && output.back() == '\n') output.pop_back();
    return "gnuplot failed (" + std::to_string(status) + ")" +
           (output.empty() ? "" : ": " + output.substr(0, 200));
  }
  return "";
}

}  // namespace sb::train
