#include "tools/replay/run_table.hpp"

#include <charconv>
#include <fstream>
#include <stdexcept>
#include <string_view>

namespace sb::replay {
namespace {

std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    out.push_back(line.substr(start, comma == std::string_view::npos ? comma : comma - start));
    if (comma == std::string_view::npos) return out;
    start = comma + 1;
  }
}

}  // namespace

std::string column_name(std::string_view prefix, int index, std::string_view suffix) {
  std::string name(prefix);
  name.append(std::to_string(index)).append(suffix);
  return name;
}

RunTable RunTable::load(const std::string& csv_path) {
  std::ifstream in(csv_path);
  if (!in) throw std::runtime_error(csv_path + ": cannot open the trajectory");
  RunTable t;
  t.path_ = csv_path;
  std::string line;
  if (std::getline(in, line) && !line.empty() && line.back() == '\r') line.pop_back();
  if (line.empty()) {
    throw std::runtime_error(csv_path + ": empty trajectory (no header)");
  }
  for (std::string_view name : split(line)) t.names_.emplace_back(name);
  if (t.column("time_s") < 0) throw std::runtime_error(csv_path + ": not a trajectory CSV");
  std::size_t line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();  // a file saved with CRLF
    if (line.empty()) continue;
    const std::vector<std::string_view> fields = split(line);
    if (fields.size() != t.names_.size()) {
      throw std::runtime_error(csv_path + ":" + std::to_string(line_no) + ": " +
                               std::to_string(fields.size()) + " fields, the header has " +
                               std::to_string(t.names_.size()));
    }
    for (std::string_view f : fields) {
      double v = 0.0;
      const auto [ptr, ec] = std::from_chars(f.data(), f.data() + f.size(), v);
      if (ec != std::errc{} || ptr != f.data() + f.size()) {
        throw std::runtime_error(csv_path + ":" + std::to_string(line_no) + ": '" + std::string(f) +
                                 "' is not a number");
      }
      t.values_.push_back(v);
    }
    ++t.rows_;
  }
  if (t.rows_ == 0) throw std::runtime_error(csv_path + ": the trajectory has no rows");
  return t;
}

int RunTable::column(const std::string& name) const {
  for (std::size_t i = 0; i < names_.size(); ++i) {
    if (names_[i] == name) return static_cast<int>(i);
  }
  return -1;
}

int RunTable::require(const std::string& name) const {
  const int c = column(name);
  if (c < 0) throw std::runtime_error(path_ + ": no column " + name);
  return c;
}

}  // namespace sb::replay
