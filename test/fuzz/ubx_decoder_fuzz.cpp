// libFuzzer target for the UBX framer and decoder.
//
// Two modes, by the first byte. 'R': the rest is a sequence of records
// [message selector][length lo][length hi][payload] handed to the decoder
// directly, so mutated payloads reach the message decoders without having to
// keep a valid checksum (seeds: records cut from the real captures). Any
// other byte: the whole input is a byte stream (the first byte also picks a
// chunk size).
// Checks, each ending the run with a trap when broken:
//   - chunked feeding gives the same framer statistics as the whole stream;
//   - every byte is accounted for: frame bytes plus dropped bytes equal the
//     bytes fed after finish();
//   - every frame handed to the decoder is a checksum-valid copy of the bytes;
//   - decoded epochs stay within the ObsEpoch capacity.
// Out-of-bounds reads are caught by ASan, undefined behaviour by UBSan.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <span>

#include "gici/ubx/decoder.hpp"
#include "gici/ubx/framer.hpp"

namespace {

void require(bool condition) {
  if (!condition) {
    __builtin_trap();
  }
}

class CheckingHandler : public gici::ubx::Handler {
 public:
  void on_epoch(const gici::ObsEpoch& epoch) override {
    require(epoch.num_sats <= gici::kMaxSatsPerEpoch);
    for (const auto& sat : epoch.view()) {
      require(sat.num_signals <= gici::kMaxSignalsPerSat);
    }
  }
};

class CheckingDecoder : public gici::ubx::FrameSink {
 public:
  explicit CheckingDecoder(gici::ubx::Decoder& decoder) : decoder_(decoder) {}
  void on_frame(const gici::ubx::Frame& frame) override {
    require(frame.bytes.size() == frame.payload.size() + 8);
    const std::uint16_t ck = gici::ubx::checksum(frame.bytes.subspan(2, frame.bytes.size() - 4));
    require((ck & 0xFF) == frame.bytes[frame.bytes.size() - 2]);
    require((ck >> 8) == frame.bytes[frame.bytes.size() - 1]);
    decoder_.on_frame(frame);
  }

 private:
  gici::ubx::Decoder& decoder_;
};

constexpr std::uint16_t kKeys[] = {gici::ubx::kRxmRawx,
                                   gici::ubx::kRxmRaw,
                                   gici::ubx::kRxmSfrbx,
                                   gici::ubx::kRxmSfrb,
                                   gici::ubx::kNavPvt,
                                   gici::ubx::kTimTp,
                                   0x0A04};

void records(std::span<const std::uint8_t> in) {
  CheckingHandler handler;
  gici::ubx::Decoder decoder(handler);
  while (in.size() >= 3) {
    const std::uint16_t key = kKeys[in[0] % (sizeof(kKeys) / sizeof(kKeys[0]))];
    const std::size_t length = std::min<std::size_t>(in[1] | (in[2] << 8), in.size() - 3);
    gici::ubx::Frame frame;
    frame.msg_class = static_cast<std::uint8_t>(key >> 8);
    frame.msg_id = static_cast<std::uint8_t>(key & 0xFF);
    frame.payload = in.subspan(3, length);
    frame.bytes = frame.payload;
    (void)decoder.decode(frame);
    in = in.subspan(3 + length);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> bytes(data, size);
  if (size > 0 && data[0] == 'R') {
    records(bytes.subspan(1));
    return 0;
  }
  CheckingHandler handler;
  gici::ubx::Decoder decoder(handler);
  CheckingDecoder sink(decoder);
  gici::ubx::Framer whole;
  whole.feed(bytes, sink);
  whole.finish(sink);
  const auto& s = whole.stats();
  require(s.bytes_fed == size);
  require(s.frame_bytes + s.dropped_bytes == s.bytes_fed);

  const std::size_t chunk = size == 0 ? 1 : 1 + data[0] % 97;
  gici::ubx::Decoder decoder2(handler);
  CheckingDecoder sink2(decoder2);
  gici::ubx::Framer chunked;
  for (std::size_t pos = 0; pos < size; pos += chunk) {
    chunked.feed(bytes.subspan(pos, std::min(chunk, size - pos)), sink2);
  }
  chunked.finish(sink2);
  require(chunked.stats() == s);
  require(decoder2.stats().frames == decoder.stats().frames);
  require(decoder2.stats().ephemerides == decoder.stats().ephemerides);
  return 0;
}
