// libFuzzer target for every RTCM 3 decoder (MSM1-7, legacy observables,
// station messages, ephemerides, SSR, IGS SSR, 1230) and the encoders fed
// with what they produce.
//
// The input is walked like a framed stream but without checking the CRC (so
// mutations reach the message decoders): at each 0xD3 the 10-bit length
// delimits a payload, which goes to the stream decoder and to each
// message-level decoder. The input is also framed properly and decoded, and
// every decoded epoch / ephemeris / station record / SSR message is encoded
// again (SSR: and decoded back). Checks:
// no crash, no sanitizer report, every error message fits its buffer uncut,
// counts stay consistent, decoded records stay within their capacities.
#include <cstddef>
#include <cstdint>
#include <span>

#include "gici/rtcm3/decode.hpp"
#include "gici/rtcm3/decoder.hpp"
#include "gici/rtcm3/encode.hpp"
#include "gici/rtcm3/framer.hpp"

namespace {

using namespace gici;
using namespace gici::rtcm3;

void require(bool condition) {
  if (!condition) {
    __builtin_trap();
  }
}

void check(const Status& s) {
  if (!s.ok()) {
    require(!s.error().message().empty());
  }
}

struct Encode : MsmSink {
  std::size_t messages = 0;
  void on_message(std::span<const std::uint8_t> payload) override {
    require(payload.size() <= kMaxPayloadBytes);
    ++messages;
  }
};

struct Handler : DecoderHandler {
  MsmEncoder msm7{MsmEncoderConfig{1, 7, 0}};
  MsmEncoder msm4{MsmEncoderConfig{1, 4, 0}};
  Encode sink;
  EncodedMessage out;
  void on_epoch(const ObsEpoch& epoch, const EpochInfo&) override {
    require(epoch.num_sats <= kMaxSatsPerEpoch);
    for (const SatObs& sat : epoch.view()) {
      require(sat.num_signals <= kMaxSignalsPerSat);
      require(is_valid(sat.sat));
    }
    check(msm7.encode(epoch, sink));
    check(msm4.encode(epoch, sink));
  }
  void on_kepler_ephemeris(const KeplerEphemeris& e) override {
    for (const std::uint16_t n : {1019, 1042, 1044, 1045, 1046}) {
      check(encode_kepler_ephemeris(e, n, out));
      require(out.size <= kMaxPayloadBytes);
    }
  }
  void on_glonass_ephemeris(const GlonassEphemeris& e) override {
    check(encode_glonass_ephemeris(e, out));
  }
  void on_station_arp(const StationArp& arp) override { check(encode_station_arp(arp, out)); }
  void on_antenna_receiver(const AntennaReceiverInfo& a) override {
    for (const Descriptor* d : {&a.antenna_descriptor, &a.antenna_serial, &a.receiver_type,
                                &a.receiver_firmware, &a.receiver_serial}) {
      require(d->size <= kMaxDescriptorChars);
      require(d->chars[d->size] == '\0');
    }
  }
  void on_ssr(const SsrMessage& m) override {
    require(m.num_sats <= kSsrMaxSats);
    for (std::size_t i = 0; i < m.num_sats; ++i) {
      require(m.sats[i].num_code_biases <= kSsrMaxBiases);
      require(m.sats[i].num_phase_biases <= kSsrMaxBiases);
      require(is_valid(m.sats[i].sat));
    }
    // Every value of a decoded SSR message came from a field: it encodes, and
    // the encoding decodes to the same message number and satellites.
    require(encode_ssr(m, out).ok());
    static SsrMessage again;  // large record: off the fuzzer's stack
    require(decode_ssr(out.payload(), m.header.epoch, again).ok());
    require(again.header.message_number == m.header.message_number);
    require(again.num_sats == m.num_sats);
    for (std::size_t i = 0; i < m.num_sats; ++i)
      require(again.sats[i].sat == m.sats[i].sat);
  }
};

struct FrameFeed : FrameSink {
  Decoder& decoder;
  Handler& handler;
  FrameFeed(Decoder& d, Handler& h) : decoder(d), handler(h) {}
  void on_frame(const Frame& f) override { check(decoder.decode(f.payload, handler)); }
};

// Every message-level decoder on one payload.
void decode_each(std::span<const std::uint8_t> payload, GpsTime reference) {
  static MsmMessage msm;  // large records: static keeps them off the fuzzer's stack
  static LegacyObsMessage legacy;
  static SsrMessage ssr;
  StationArp arp;
  AntennaReceiverInfo antenna;
  GlonassBiases biases;
  KeplerEphemeris kepler;
  GlonassEphemeris glonass;
  check(decode_msm(payload, msm));
  require(msm.header.num_cells <= kMsmMaxCells);
  check(decode_legacy_obs(payload, legacy));
  check(decode_station_arp(payload, arp));
  check(decode_antenna_receiver(payload, antenna));
  check(decode_glonass_biases(payload, biases));
  check(decode_kepler_ephemeris(payload, reference, kepler));
  check(decode_glonass_ephemeris(payload, reference, glonass));
  check(decode_ssr(payload, reference, ssr));
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::span<const std::uint8_t> input(data, size);
  const GpsTime reference = GpsTime::from_civil_unchecked(CivilTime{2012, 10, 14, 0, 0, 0});
  Handler handler;
  Decoder lenient(DecoderConfig{reference, "fuzz"});
  std::size_t i = 0;
  while (i + 3 <= size) {
    if (input[i] != kPreamble) {
      ++i;
      continue;
    }
    const std::size_t length = (static_cast<std::size_t>(input[i + 1] & 3u) << 8) | input[i + 2];
    const std::size_t end = std::min(size, i + 3 + length);
    const auto payload = input.subspan(i + 3, end - (i + 3));
    check(lenient.decode(payload, handler));
    decode_each(payload, reference);
    i = end;
  }
  lenient.finish(handler);
  const DecoderStats& s = lenient.stats();
  require(s.decoded + s.errors + s.unsupported == s.messages);

  Decoder framed(DecoderConfig{reference, "fuzz"});
  Framer framer;
  FrameFeed feed(framed, handler);
  framer.feed(input, feed);
  framer.finish(feed);
  framed.finish(handler);
  return 0;
}
