// libFuzzer target: superball-protocol's candump -L decoder (tools/protocol) with the committed
// docs/superball.dbc. Any line decodes or names its problem; a classic data frame that parses is
// written back (format_candump_line) and parses to the same frame.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include "tests/fuzz/fuzz_input.hpp"
#include "tools/protocol/candump_decoder.hpp"

namespace {

const sb::protocol::CandumpDecoder& decoder() {
  static const sb::protocol::CandumpDecoder d = [] {
    sb::protocol::DbcParseResult r = sb::protocol::load_dbc_file(SB_DBC_FILE);
    if (!r.dbc) {
      std::fprintf(stderr, "fuzz_candump: %s: %s\n", SB_DBC_FILE, r.error.c_str());
      std::abort();
    }
    return sb::protocol::CandumpDecoder(std::move(*r.dbc));
  }();
  return d;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace sb;
  const std::string_view line(reinterpret_cast<const char*>(data), size);
  const protocol::DecodedFrame d = decoder().decode_line(line);
  (void)protocol::format_decoded(d);
  const protocol::CandumpParseResult p = protocol::parse_candump_line(line);
  fuzz::check(p.frame.has_value() != !p.error.empty(), "a parse is neither a frame nor an error");
  if (!p.frame || p.frame->extended || p.frame->remote || p.frame->fd || p.frame->data.size() > 8) {
    return 0;
  }
  const std::string again = protocol::format_candump_line(p.frame->timestamp, p.frame->interface,
                                                          p.frame->id, p.frame->data);
  const protocol::CandumpParseResult q = protocol::parse_candump_line(again);
  fuzz::check(q.frame && q.frame->id == p.frame->id && q.frame->data == p.frame->data &&
                  q.frame->timestamp == p.frame->timestamp &&
                  q.frame->interface == p.frame->interface,
              "a written candump line reads back another frame");
  return 0;
}
