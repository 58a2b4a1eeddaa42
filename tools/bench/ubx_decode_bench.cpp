// UBX decode throughput on the real gins-walk capture (gnss_1730.ubx,
// 1551471 bytes: 536 RXM-RAWX epochs of ~70 signals, 536 NAV-PVT, 2328
// RXM-SFRBX, NMEA between them): framing alone, and framing plus full
// decoding (observations, navigation bits, PVT). Bytes per second are those
// of the file, items per second are RAWX epochs. The data is read once,
// outside the timed loop; a missing data folder skips with a message.
#include <benchmark/benchmark.h>

#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "gici/ubx/decoder.hpp"
#include "gici/ubx/framer.hpp"

namespace {

using namespace gici;
using namespace gici::ubx;

const std::vector<std::uint8_t>& walk() {
  static const std::vector<std::uint8_t> bytes = [] {
    std::ifstream in(std::string(GICI_SHARED_DATA_DIR) + "/gins-walk/gnss_1730.ubx",
                     std::ios::binary);
    return std::vector<std::uint8_t>(std::istreambuf_iterator<char>(in), {});
  }();
  return bytes;
}

struct CountFrames : FrameSink {
  std::size_t frames = 0;
  void on_frame(const Frame&) override { ++frames; }
};

struct Epochs : Handler {
  std::size_t epochs = 0, signals = 0;
  void on_epoch(const ObsEpoch& e) override {
    ++epochs;
    signals += e.num_signals();
  }
};

void BM_UbxFrameGinsWalk(benchmark::State& state) {
  const auto& data = walk();
  if (data.empty()) {
    state.SkipWithError("gnss_1730.ubx not found in GICI_SHARED_DATA_DIR/gins-walk");
    return;
  }
  for (auto _ : state) {
    Framer framer;
    CountFrames sink;
    framer.feed(data, sink);
    framer.finish(sink);
    benchmark::DoNotOptimize(sink.frames);
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * data.size()));
}
BENCHMARK(BM_UbxFrameGinsWalk)->Unit(benchmark::kMillisecond);

void BM_UbxDecodeGinsWalk(benchmark::State& state) {
  const auto& data = walk();
  if (data.empty()) {
    state.SkipWithError("gnss_1730.ubx not found in GICI_SHARED_DATA_DIR/gins-walk");
    return;
  }
  Epochs handler;
  Decoder decoder(handler);  // constructed once, as on the board; the state carries over
  std::size_t epochs = 0;
  for (auto _ : state) {
    Framer framer;
    const std::size_t before = handler.epochs;
    framer.feed(data, decoder);
    framer.finish(decoder);
    epochs += handler.epochs - before;
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * data.size()));
  state.SetItemsProcessed(static_cast<std::int64_t>(epochs));
  state.counters["epochs_per_pass"] =
      static_cast<double>(epochs) / static_cast<double>(state.iterations());
}
BENCHMARK(BM_UbxDecodeGinsWalk)->Unit(benchmark::kMillisecond);

}  // namespace
