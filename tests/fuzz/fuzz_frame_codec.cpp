// libFuzzer target: one arbitrary frame through every frame decoder of firmware/protocol -- the
// generic table-walking codec, its compile-time version per message, and the typed decoders.
// Properties: no crash or undefined behaviour; the two generic decoders agree on every message;
// a frame a decoder takes re-encodes to a frame with the same signal bits; a typed decode is a
// fixed point after one round (decode, encode, decode, encode gives the same frame).
#include <cstdint>
#include <utility>

#include "firmware/protocol/messages.hpp"
#include "firmware/protocol/signal_codec.hpp"
#include "tests/fuzz/fuzz_input.hpp"

namespace {

using namespace sb;
namespace proto = fw::proto;
using fuzz::check;

hal::CanFrame frame_from(fuzz::Input& in) {
  hal::CanFrame f;
  f.id = static_cast<std::uint16_t>(in.u16() & hal::kMaxStandardId);
  f.dlc = in.u8();  // deliberately unchecked: a driver's dlc above 8 must be refused, not read
  for (auto& b : f.data) b = in.u8();
  return f;
}

std::uint64_t signal_bits_mask(const proto::MessageDesc& m) {
  std::uint64_t mask = 0;
  for (int i = 0; i < m.signal_count(); ++i) {
    mask |= proto::low_bits_mask(m.signals[i].bit_length) << m.signals[i].start_bit;
  }
  return mask;
}

template <proto::MsgId M>
void generic_codecs(const hal::CanFrame& f) {
  constexpr const proto::MessageDesc& m = proto::message(M);
  proto::RawSignals raw_table{};
  proto::RawSignals raw_fixed{};
  int inst_table = -1;
  int inst_fixed = -1;
  const bool ok_table = proto::unpack_message(m, f, raw_table, inst_table);
  const bool ok_fixed = proto::unpack_message<M>(f, raw_fixed, inst_fixed);
  check(ok_table == ok_fixed, "table and compile-time decoders disagree on taking a frame");
  if (!ok_table) return;
  check(inst_table == inst_fixed && raw_table == raw_fixed,
        "table and compile-time decoders disagree on a signal");
  check(inst_table >= 0 && inst_table < m.node_count && f.dlc >= m.dlc && f.dlc <= 8,
        "a decoder took a frame it should refuse");
  for (int i = 0; i < m.signal_count(); ++i) {
    const proto::SignalDesc& s = m.signals[i];
    check(raw_table[i] >= proto::raw_min(s) && raw_table[i] <= proto::raw_max(s),
          "a raw signal outside its width");
  }
  hal::CanFrame back;
  check(proto::pack_message(m, inst_table, raw_table, back), "a decoded frame does not re-encode");
  hal::CanFrame back_fixed;
  check(proto::pack_message<M>(inst_table, raw_table, back_fixed) && back_fixed == back,
        "table and compile-time encoders disagree");
  const std::uint64_t mask = signal_bits_mask(m);
  proto::Payload in_payload = f.data;
  check(
      back.id == f.id && (proto::load_le(back.data) & mask) == (proto::load_le(in_payload) & mask),
      "re-encoding changed a signal bit");
}

template <std::size_t... I>
void all_generic(const hal::CanFrame& f, std::index_sequence<I...> /*unused*/) {
  (generic_codecs<static_cast<proto::MsgId>(I)>(f), ...);
}

template <typename Msg>
void typed_codec(const hal::CanFrame& f) {
  Msg a{};
  if (!proto::decode(f, a)) return;
  hal::CanFrame fa;
  check(proto::encode(a, fa), "a decoded message does not encode");
  Msg b{};
  check(proto::decode(fa, b), "an encoded message does not decode");
  hal::CanFrame fb;
  check(proto::encode(b, fb) && fb == fa, "a typed decode is no fixed point after one round");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::Input in(data, size);
  const hal::CanFrame f = frame_from(in);
  all_generic(f, std::make_index_sequence<proto::kMessageCount>{});
  typed_codec<proto::EstopMsg>(f);
  typed_codec<proto::StrutStatusMsg>(f);
  typed_codec<proto::GoalMsg>(f);
  typed_codec<proto::EndcapContactsMsg>(f);
  typed_codec<proto::MuscleSetpointMsg>(f);
  typed_codec<proto::MuscleRestLengthMsg>(f);
  typed_codec<proto::MuscleTensionMsg>(f);
  typed_codec<proto::HeartbeatMsg>(f);
  typed_codec<proto::UploadBeginMsg>(f);
  typed_codec<proto::UploadDataMsg>(f);
  typed_codec<proto::UploadEndMsg>(f);
  typed_codec<proto::UploadCancelMsg>(f);
  typed_codec<proto::UploadAckMsg>(f);
  typed_codec<proto::UploadAbortMsg>(f);
  typed_codec<proto::PoolQueryMsg>(f);
  typed_codec<proto::PoolSlotMsg>(f);
  typed_codec<proto::PoolSlotOriginMsg>(f);
  typed_codec<proto::CommandBeginMsg>(f);
  typed_codec<proto::CommandArgsMsg>(f);
  typed_codec<proto::CommandSignatureMsg>(f);
  typed_codec<proto::CommandReplyMsg>(f);
  return 0;
}
