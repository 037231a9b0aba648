#pragma once
// The command a pool file records as its origin: a pool committed from one machine must read the
// same on every other, so no path of the machine that trained it may be in the text.
#include <filesystem>
#include <string>
#include <vector>

namespace sb::cli {

// `word` as a record shows it: a path (a word with a '/'; after the '=' of `--option=value`)
// relative to `repo` when it lies inside it (relative words are taken from `cwd`), else its file
// name when it is absolute; anything else (a `key=value` setting too) as typed.
std::string portable_word(const std::string& word, const std::filesystem::path& cwd,
                          const std::filesystem::path& repo);

// argv as a person at the repository's top would retype it: the program by its file name, every
// other word through portable_word, quoted where the shell would split it.
std::string portable_command_line(const std::vector<std::string>& argv,
                                  const std::filesystem::path& cwd,
                                  const std::filesystem::path& repo);

// The same for this process: its command line (/proc/self/cmdline; `fallback` when /proc says
// nothing) and its working directory, against the source tree the binary was built from.
std::string own_portable_command_line(const std::string& fallback);
std::string own_portable_word(const std::string& word);

}  // namespace sb::cli
