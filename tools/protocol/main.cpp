// superball-protocol-gen: writes docs/protocol.md and docs/superball.dbc from the firmware's CAN
// table, and decodes candump -L captures through a DBC file.
//
//   superball-protocol-gen generate --doc docs/protocol.md --dbc docs/superball.dbc
//                                   --drive-dbc docs/drive_bus.dbc
//   superball-protocol-gen decode --dbc docs/superball.dbc bus.log     ("-": standard input)
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <fstream>
#include <iostream>
#include <string>

#include "tools/protocol/candump_decoder.hpp"
#include "tools/protocol/dbc_writer.hpp"
#include "tools/protocol/drive_bus_dbc.hpp"
#include "tools/protocol/protocol_doc.hpp"

namespace {

bool write_file(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  out.close();
  if (!out) {
    std::fprintf(stderr, "superball-protocol-gen: cannot write %s\n", path.c_str());
    return false;
  }
  return true;
}

int generate(const std::string& doc_path, const std::string& dbc_path,
             const std::string& drive_dbc_path) {
  if (doc_path.empty() && dbc_path.empty() && drive_dbc_path.empty()) {
    std::fprintf(stderr, "superball-protocol-gen: generate needs --doc, --dbc or --drive-dbc\n");
    return 2;
  }
  bool ok = true;
  if (!doc_path.empty()) ok = write_file(doc_path, sb::protocol::make_protocol_doc()) && ok;
  if (!dbc_path.empty()) ok = write_file(dbc_path, sb::protocol::make_dbc()) && ok;
  if (!drive_dbc_path.empty()) {
    ok = write_file(drive_dbc_path, sb::protocol::make_drive_bus_dbc()) && ok;
  }
  return ok ? 0 : 1;
}

int decode(const std::string& dbc_path, const std::string& log_path, bool only_known) {
  sb::protocol::DbcParseResult dbc = sb::protocol::load_dbc_file(dbc_path);
  if (!dbc.dbc) {
    std::fprintf(stderr, "superball-protocol-gen: %s\n", dbc.error.c_str());
    return 2;
  }
  std::ifstream file;
  std::istream* in = &std::cin;
  if (log_path != "-") {
    file.open(log_path);
    if (!file) {
      std::fprintf(stderr, "superball-protocol-gen: cannot open %s\n", log_path.c_str());
      return 2;
    }
    in = &file;
  }
  const sb::protocol::CandumpDecoder decoder(std::move(*dbc.dbc));
  std::string line;
  long bad_lines = 0;
  while (std::getline(*in, line)) {
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const sb::protocol::DecodedFrame f = decoder.decode_line(line);
    if (f.frame.interface.empty()) {
      ++bad_lines;
      std::fprintf(stderr, "superball-protocol-gen: skipped line (%s): %s\n", f.problem.c_str(),
                   line.c_str());
      continue;
    }
    if (only_known && f.message == nullptr) continue;
    std::printf("%s\n", sb::protocol::format_decoded(f).c_str());
  }
  return bad_lines == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"superball-protocol-gen: the CAN table as protocol.md and DBC; candump decoding"};
  app.require_subcommand(1);

  std::string doc_path;
  std::string dbc_out;
  std::string drive_dbc_out;
  CLI::App* gen = app.add_subcommand("generate", "write docs/protocol.md and docs/superball.dbc");
  gen->add_option("--doc", doc_path, "where to write the protocol document (Markdown)");
  gen->add_option("--dbc", dbc_out, "where to write the DBC file");
  gen->add_option("--drive-dbc", drive_dbc_out, "where to write the drive bus's DBC file");

  std::string dbc_in;
  std::string log_path;
  bool only_known = false;
  CLI::App* dec = app.add_subcommand("decode", "decode a candump -L log through a DBC file");
  dec->add_option("--dbc", dbc_in, "the DBC file (docs/superball.dbc)")->required();
  dec->add_option("log", log_path, "candump -L log, '-' for standard input")->required();
  dec->add_flag("--known", only_known, "print only frames whose id is in the DBC");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    if (*gen) return generate(doc_path, dbc_out, drive_dbc_out);
    return decode(dbc_in, log_path, only_known);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "superball-protocol-gen: error: %s\n", e.what());
    return 1;
  }
}
