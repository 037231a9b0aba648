// libFuzzer target (clang -fsanitize=fuzzer): random frame sequences into the board's
// UploadServer. It must never crash, never write the active slot, and never store bytes that
// were not sent: every 7-byte chunk of a stored record is the payload of a data frame with that
// sequence number from the holder's session since the begin the server took, and the whole is what
// upload_end's CRC named. The input is a list of operations (see run_op); a genuine signed record
// is on hand so that the fuzzer can reach the check-and-store path.
#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <set>
#include <vector>

#include "firmware/upload/upload_server.hpp"
#include "hal/crc32.hpp"
#include "tests/unit/fake_verifier.hpp"
#include "tests/unit/firmware_fakes.hpp"
#include "tests/unit/strut_bench.hpp"

namespace {

using namespace sb;
using Chunk = std::array<std::uint8_t, fw::proto::kUploadDataBytes>;
constexpr int kStrut = 1;

struct Input {
  const std::uint8_t* data;
  std::size_t size;
  std::size_t pos = 0;
  std::uint8_t next() { return pos < size ? data[pos++] : 0; }
  bool empty() const { return pos >= size; }
};

class SpyStore : public fw::test::FakeStore {
 public:
  bool write(int slot, std::span<const std::uint8_t> bytes) override {
    if (slot == active) std::abort();  // the active slot is never written
    written.assign(bytes.begin(), bytes.end());
    ++writes;
    return FakeStore::write(slot, bytes);
  }
  std::vector<std::uint8_t> written;
  int writes = 0;
};

struct Harness {
  Harness() : server(kStrut, can, store, trust, fw::RestLengthLimits{}, fw::UploadConfig{}) {
    trust.verifier = &verifier;
    trust.robot_key = fw::test::fake_key(1);
    const fw::Pool pool = fw::make_pool(0x1234, fw::test::ramp_targets(0.65f, 0.003f));
    record = fw::test::fake_signed_record(pool, trust.robot_key);
    version = pool.version;
    pool_crc = pool.crc32;
  }

  void feed(const hal::CanFrame& f) {
    fw::proto::UploadBeginMsg b;
    fw::proto::UploadDataMsg d;
    fw::proto::UploadEndMsg e;
    if (fw::proto::decode(f, d) && d.sequence <= fw::kMaxUploadFrames) {
      if (sent[d.session].empty()) sent[d.session].assign(fw::kMaxUploadFrames + 1, {});
      sent[d.session][d.sequence].insert(d.data);
    } else if (fw::proto::decode(f, e)) {
      end_crcs[e.session].insert(e.transfer_crc32);
    }
    const std::uint32_t begun = server.stats().begun;
    server.on_frame(f, now);
    // Only a begin the server takes starts a transfer afresh: one it ignores (a record of the
    // same session already being checked and stored) leaves that record's chunks the ones sent.
    if (server.stats().begun != begun && fw::proto::decode(f, b)) {
      sent[b.session].assign(fw::kMaxUploadFrames + 1, {});
    }
  }

  void step(std::uint64_t dt_us, bool may_write) {
    const int holder = server.holder();
    const int writes = store.writes;
    now += dt_us;
    server.step(now, may_write);
    if (store.writes == writes) return;
    // A write: of the holder's bytes, chunk by chunk, under a CRC its end frame named.
    if (holder < 0 || !may_write) std::abort();
    const std::vector<std::uint8_t>& w = store.written;
    for (std::size_t off = 0, k = 1; off < w.size(); off += 7, ++k) {
      bool found = false;
      for (const Chunk& c : sent[holder][k]) {
        bool same = true;
        for (std::size_t i = 0; i < 7 && off + i < w.size(); ++i) same = same && c[i] == w[off + i];
        found = found || same;
      }
      if (!found) std::abort();
    }
    if (end_crcs[holder].count(sb::crc32(w)) == 0) std::abort();
    if (fw::check_pool_record(w, fw::RestLengthLimits{}, trust) != fw::PoolError::kOk) std::abort();
  }

  hal::CanFrame genuine_data(int session, int seq, bool ack) const {
    fw::proto::UploadDataMsg m{
        .session = session, .sequence = static_cast<std::uint8_t>(seq & 0x7F), .ack_request = ack};
    const std::size_t off = static_cast<std::size_t>((seq & 0x7F) - 1) * 7;
    for (std::size_t i = 0; i < 7 && seq >= 1 && off + i < record.size(); ++i)
      m.data[i] = record[off + i];
    hal::CanFrame f;
    fw::proto::encode(m, f);
    return f;
  }

  void run_op(Input& in) {
    const std::uint8_t op = in.next();
    const int session = in.next() & 0x0F;
    hal::CanFrame f;
    switch (op % 8) {
      case 0: {  // begin: the genuine announcement, or fields from the input
        const std::uint8_t how = in.next();
        fw::proto::UploadBeginMsg m{.session = session,
                                    .targets = static_cast<std::uint8_t>(in.next() & 0x3F),
                                    .size = static_cast<std::uint16_t>(record.size()),
                                    .pool_version = static_cast<std::uint16_t>(version),
                                    .pool_crc32 = pool_crc};
        if ((how & 1) != 0)
          m.size = static_cast<std::uint16_t>((in.next() | in.next() << 8) & 0x3FF);
        if ((how & 2) != 0) m.pool_crc32 ^= in.next();
        fw::proto::encode(m, f);
        feed(f);
        break;
      }
      case 1: {  // one genuine data frame
        const std::uint8_t s = in.next();
        feed(genuine_data(session, s & 0x7F, (s & 0x80) != 0));
        break;
      }
      case 2: {  // a data frame with the input's payload
        const std::uint8_t s = in.next();
        fw::proto::UploadDataMsg m{.session = session,
                                   .sequence = static_cast<std::uint8_t>(s & 0x7F),
                                   .ack_request = (s & 0x80) != 0};
        for (std::uint8_t& b : m.data) b = in.next();
        fw::proto::encode(m, f);
        feed(f);
        break;
      }
      case 3: {  // end: the genuine CRC, or one from the input
        fw::proto::UploadEndMsg m{
            .session = session,
            .transfer_crc32 = sb::crc32(record),
            .frames = static_cast<std::uint8_t>(fw::upload_frames_for(record.size()))};
        const std::uint8_t how = in.next();
        if ((how & 1) != 0) m.transfer_crc32 = in.next() | in.next() << 8 | in.next() << 16;
        if ((how & 2) != 0) m.frames = in.next() & 0x7F;
        fw::proto::encode(m, f);
        feed(f);
        break;
      }
      case 4: {
        fw::proto::UploadCancelMsg m{.session = session,
                                     .targets = static_cast<std::uint8_t>(in.next() & 0x3F),
                                     .reason = in.next()};
        fw::proto::encode(m, f);
        feed(f);
        break;
      }
      case 5: {
        const std::uint8_t dt = in.next();
        step(static_cast<std::uint64_t>(dt) * 10'000, (op & 0x80) == 0);
        break;
      }
      case 6: {  // any frame of the upload classes, any length
        f.id = static_cast<std::uint16_t>(0x380 + ((session << 4 | in.next()) % 0x180));
        f.dlc = static_cast<std::uint8_t>(in.next() % 9);
        for (std::uint8_t& b : f.data) b = in.next();
        feed(f);
        break;
      }
      case 7: {  // a genuine block of up to 16 from the input's first frame
        const int first = in.next() & 0x7F;
        const int last = std::min(first + 15, fw::upload_frames_for(record.size()));
        for (int s = first; s <= last; ++s) feed(genuine_data(session, s, s == last));
        break;
      }
    }
  }

  std::uint64_t now = 1'000'000;
  fw::test::FakeCanPort can;
  SpyStore store;
  fw::test::FakeVerifier verifier;
  fw::PoolTrust trust;
  fw::UploadServer server;
  std::array<std::uint8_t, fw::kPoolRecordBytes> record{};
  std::uint32_t version = 0;
  std::uint32_t pool_crc = 0;
  std::array<std::vector<std::set<Chunk>>, fw::proto::kUploadSessions> sent{};
  std::array<std::set<std::uint32_t>, fw::proto::kUploadSessions> end_crcs{};
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Harness h;
  Input in{data, size};
  h.step(0, true);
  for (int ops = 0; !in.empty() && ops < 4096; ++ops) {
    h.run_op(in);
    if (h.can.sent.size() > 400) h.can.sent.clear();
  }
  h.step(10'000, true);
  return 0;
}
