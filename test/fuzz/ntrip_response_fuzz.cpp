// libFuzzer target for the NTRIP reply parser.
//
// The input is what a caster sends. Checks (a trap ends the run when broken):
//   - feeding it in chunks (split chosen by a hash of the input) and one byte
//     at a time gives the same reply, payload, status and statistics as
//     feeding it whole;
//   - every byte is accounted for: header + payload + discarded = fed;
//   - the payload is never longer than the input.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include "gici/ntrip/protocol.hpp"

namespace {

using gici::ntrip::ParserStats;
using gici::ntrip::PayloadSink;
using gici::ntrip::Reply;
using gici::ntrip::ResponseParser;

void require(bool condition) {
  if (!condition) {
    __builtin_trap();
  }
}

class Collect final : public PayloadSink {
 public:
  void on_payload(std::span<const std::uint8_t> bytes) override {
    data.append(reinterpret_cast<const char*>(bytes.data()), bytes.size());
  }
  std::string data;
};

struct Outcome {
  bool ok = true;
  std::string message;
  Reply reply = Reply::kPending;
  int status_code = 0;
  bool finished = false;
  std::string payload;
  ParserStats stats;
};

Outcome run(std::span<const std::uint8_t> input, std::size_t step) {
  ResponseParser parser;
  Collect sink;
  Outcome out;
  for (std::size_t at = 0; at < input.size(); at += step) {
    const auto piece = input.subspan(at, std::min(step, input.size() - at));
    const gici::Status status = parser.feed(piece, sink);
    if (!status.ok() && out.ok) {
      out.ok = false;
      out.message.assign(status.error().message());
    }
  }
  out.reply = parser.reply();
  out.status_code = parser.status_code();
  out.finished = parser.finished();
  out.payload = sink.data;
  out.stats = parser.stats();
  return out;
}

bool same(const Outcome& a, const Outcome& b) {
  return a.ok == b.ok && a.message == b.message && a.reply == b.reply &&
         a.status_code == b.status_code && a.finished == b.finished && a.payload == b.payload &&
         a.stats.bytes_fed == b.stats.bytes_fed && a.stats.header_bytes == b.stats.header_bytes &&
         a.stats.payload_bytes == b.stats.payload_bytes && a.stats.chunks == b.stats.chunks &&
         a.stats.source_table_entries == b.stats.source_table_entries &&
         a.stats.discarded_bytes == b.stats.discarded_bytes;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> input(data, size);
  std::uint32_t hash = 2166136261u;
  for (std::size_t i = 0; i < size; ++i)
    hash = (hash ^ data[i]) * 16777619u;
  const Outcome whole = run(input, size == 0 ? 1 : size);
  const Outcome chunked = run(input, 1 + hash % 97);
  require(same(whole, chunked));
  if (size <= 4096) {
    const Outcome bytewise = run(input, 1);
    require(same(whole, bytewise));
  }
  const ParserStats& s = whole.stats;
  require(s.bytes_fed == size);
  require(s.header_bytes + s.payload_bytes + s.discarded_bytes == s.bytes_fed);
  require(whole.payload.size() == s.payload_bytes);
  return 0;
}
