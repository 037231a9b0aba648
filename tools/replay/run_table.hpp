#pragma once
// A trajectory CSV (sim_hal/episode/trajectory_logger.hpp) read by column name, so files written
// before the board columns existed, or by `superball sim episode`, replay too.
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace sb::replay {

// The CSV's indexed column names: column_name("b", 3, "_alive") is "b3_alive". (Appended, not
// "b" + std::to_string(i): GCC 12 at -O3 warns falsely on that, -Wrestrict.)
std::string column_name(std::string_view prefix, int index, std::string_view suffix);

class RunTable {
 public:
  // Throws std::runtime_error with one line (path, line number) on an unreadable file, a row
  // whose field count differs from the header's, or a field that is not a number.
  static RunTable load(const std::string& csv_path);

  std::size_t rows() const { return rows_; }
  // Index of the column, or -1 when the file has none of that name.
  int column(const std::string& name) const;
  // Like column(), but throws naming the file and the missing column.
  int require(const std::string& name) const;
  double at(std::size_t row, int col) const { return values_[row * names_.size() + col]; }

 private:
  std::string path_;
  std::vector<std::string> names_;
  std::vector<double> values_;
  std::size_t rows_ = 0;
};

}  // namespace sb::replay
