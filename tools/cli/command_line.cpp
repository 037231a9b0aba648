#include "tools/cli/command_line.hpp"

#include <fstream>
#include <sstream>
#include <system_error>

namespace sb::cli {
namespace fs = std::filesystem;
namespace {

// Inside `root` when the relative path climbs no higher than it.
bool is_inside(const fs::path& p, const fs::path& root) {
  const fs::path rel = p.lexically_relative(root);
  return !rel.empty() && *rel.begin() != "..";
}

std::string portable_path(const std::string& text, const fs::path& cwd, const fs::path& repo) {
  const fs::path typed(text);
  const fs::path absolute = (typed.is_absolute() ? typed : cwd / typed).lexically_normal();
  const fs::path root = repo.lexically_normal();
  if (!repo.empty() && is_inside(absolute, root)) {
    return absolute.lexically_relative(root).generic_string();
  }
  if (!typed.is_absolute()) return text;
  // "/work/runs/final/" names "final", like "/work/runs/final".
  const fs::path name =
      absolute.has_filename() ? absolute.filename() : absolute.parent_path().filename();
  return name.empty() ? text : name.generic_string();
}

std::string shell_word(const std::string& word) {
  const bool plain = !word.empty() && word.find_first_not_of(
                                          "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                          "0123456789-_./=:,+@%") == std::string::npos;
  if (plain) return word;
  std::string q = "'";
  for (char c : word) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

}  // namespace

std::string portable_word(const std::string& word, const fs::path& cwd, const fs::path& repo) {
  const std::size_t eq = word.find('=');
  if (word.starts_with("-") && eq != std::string::npos) {
    const std::string value = word.substr(eq + 1);
    if (value.find('/') == std::string::npos) return word;
    return word.substr(0, eq + 1) + portable_path(value, cwd, repo);
  }
  if (word.find('/') == std::string::npos || eq != std::string::npos) return word;
  return portable_path(word, cwd, repo);
}

std::string portable_command_line(const std::vector<std::string>& argv, const fs::path& cwd,
                                  const fs::path& repo) {
  std::string out;
  for (std::size_t i = 0; i < argv.size(); ++i) {
    const std::string word =
        i == 0 ? fs::path(argv[0]).filename().string() : portable_word(argv[i], cwd, repo);
    if (i > 0) out += ' ';
    out += shell_word(word);
  }
  return out;
}

namespace {

fs::path own_cwd() {
  std::error_code ec;
  const fs::path cwd = fs::current_path(ec);
  return ec ? fs::path("/") : cwd;
}

}  // namespace

std::string own_portable_command_line(const std::string& fallback) {
  std::ifstream in("/proc/self/cmdline", std::ios::binary);
  std::stringstream raw;
  raw << in.rdbuf();
  std::vector<std::string> argv;
  std::string word;
  while (std::getline(raw, word, '\0')) argv.push_back(word);
  if (argv.empty()) return fallback;
  return portable_command_line(argv, own_cwd(), SB_SOURCE_DIR);
}

std::string own_portable_word(const std::string& word) {
  return portable_word(word, own_cwd(), SB_SOURCE_DIR);
}

}  // namespace sb::cli
