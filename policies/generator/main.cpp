// superball-poolgen: pool file -> the C++ table compiled into strut-fw.
//
//   superball-poolgen --pool policies/pools/default.json --out build/.../generated --name builtin
//
// writes <out>/<name>_pool.cpp. A bad pool file is one line on stderr and exit status 1, so the
// build stops there rather than flashing something else; nothing is written then.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>

#include "policies/generator/emit_table.hpp"
#include "policies/pool_file.hpp"

namespace {

constexpr const char* kTool = "superball-poolgen";

int fail(const std::string& line) {
  std::fprintf(stderr, "%s: %s\n", kTool, line.c_str());
  return 1;
}

// Through a temporary and a rename: an interrupted run never leaves half a table for the next
// build to compile.
bool write_file(const std::filesystem::path& path, const std::string& text, std::string& error) {
  std::filesystem::path tmp = path;
  tmp += ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    f << text;
    f.flush();
    if (!f) {
      error = tmp.string() + ": cannot write";
      return false;
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    error = path.string() + ": cannot replace: " + ec.message();
    std::filesystem::remove(tmp, ec);
    return false;
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Generate the built-in policy pool table from a pool file", kTool};
  std::string pool_path;
  std::string out_dir;
  std::string name = "builtin";
  std::string source_label;
  app.add_option("--pool", pool_path, "pool file (JSON, superball-pool/1)")->required();
  app.add_option("--out", out_dir, "directory for the generated source")->required();
  app.add_option("--name", name, "output is <out>/<name>_pool.cpp")->capture_default_str();
  app.add_option("--source-label", source_label,
                 "how the table names its pool file (default: the --pool path)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    return fail(std::string(e.what()) + " (see --help)");
  }
  if (source_label.empty()) source_label = pool_path;

  std::string code;
  try {
    code =
        sb::policies::emit_builtin_pool_cpp(sb::policies::read_pool_file(pool_path), source_label);
  } catch (const std::exception& e) {
    // PoolFileError is already "<file>: <problem>"; anything else is as rare as it is clear.
    return fail(e.what());
  }

  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec) return fail(out_dir + ": cannot create: " + ec.message());
  std::string error;
  if (!write_file(std::filesystem::path(out_dir) / (name + "_pool.cpp"), code, error)) {
    return fail(error);
  }
  return 0;
}
