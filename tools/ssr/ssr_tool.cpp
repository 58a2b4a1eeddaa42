#include "ssr_tool.hpp"

#include <array>
#include <cstdio>
#include <memory>

#include "gici/core/precise_products.hpp"
#include "gici/estimator/gnss/ephemeris_store.hpp"
#include "gici/estimator/gnss/precise_orbit.hpp"
#include "gici/estimator/gnss/ssr_generator.hpp"
#include "gici/products/antex.hpp"
#include "gici/products/clock_file.hpp"
#include "gici/products/sp3.hpp"
#include "gici/rinex/nav_reader.hpp"
#include "gici/rtcm3/decode.hpp"
#include "gici/rtcm3/encode.hpp"

namespace gici::ssr_tool {
namespace {

struct FileCloser {
  void operator()(std::FILE* f) const noexcept {
    if (f != nullptr)
      std::fclose(f);
  }
};

}  // namespace

Result<Summary> run(const Options& o) {
  if (o.sp3.empty())
    return make_error(Errc::kInvalidArgument, "gici-ssr: no --sp3 file");
  bool known_interval = false;
  for (unsigned i = 0; i < 16; ++i)
    known_interval = known_interval || rtcm3::ssr_update_interval_s(i) == o.interval_s;
  if (!known_interval)
    return make_error(Errc::kInvalidArgument,
                      "gici-ssr: --interval {} s is none of RTCM's SSR update intervals (1, 2, 5, "
                      "10, 15, 30, 60, 120, 240, 300, 600, 900, 1800, 3600, 7200, 10800)",
                      o.interval_s);
  if (!(o.from < o.to) || o.from.ns() % kNsPerSecond != 0)
    return make_error(Errc::kInvalidArgument,
                      "gici-ssr: --from must be a whole second before --to");
  PreciseOrbit orbit;
  for (const std::string& path : o.sp3) {
    auto read = products::read_sp3_file(path, orbit);
    if (!read.ok())
      return read.error().with_context(path);
  }
  orbit.finalize();
  std::unique_ptr<PreciseClock> clock;
  if (!o.clk.empty()) {
    clock = std::make_unique<PreciseClock>();
    auto read = products::read_clock_file(o.clk, *clock);
    if (!read.ok())
      return read.error().with_context(o.clk);
    clock->finalize();
  }
  AntennaSet antennas;
  if (!o.antex.empty()) {
    auto atx = products::read_antex_file(o.antex);
    if (!atx.ok())
      return atx.error().with_context(o.antex);
    antennas = std::move(atx->antennas);
  }
  auto nav = rinex::read_nav_file(o.nav);
  if (!nav.ok())
    return nav.error().with_context(o.nav);
  gnss::EphemerisStore store(256);
  store.add_all(nav->data);
  gnss::PreciseStatesOptions precise_options;
  precise_options.missing_antenna =
      o.missing_antenna_com ? gnss::MissingAntenna::kNoOffset : gnss::MissingAntenna::kReject;
  const gnss::PreciseStates precise(orbit, clock.get(), o.antex.empty() ? nullptr : &antennas,
                                    &store, precise_options);
  gnss::SsrGeneratorOptions gen;
  gen.interval_s = o.interval_s;
  gen.provider_id = o.provider_id;
  gen.solution_id = o.solution_id;
  gen.iod_ssr = o.iod_ssr;
  gnss::SsrGenerator generator(store, precise, gen);

  std::unique_ptr<std::FILE, FileCloser> out(std::fopen(o.output.c_str(), "wb"));
  if (!out)
    return make_error(Errc::kIo, "gici-ssr: {}: cannot open for writing", o.output);
  Summary summary;
  summary.first = o.from;
  SsrMessage message;
  rtcm3::EncodedMessage encoded;
  std::array<std::uint8_t, rtcm3::kMaxFrameBytes> frame{};
  for (GpsTime t = o.from; t < o.to; t = t + Duration::from_seconds(o.interval_s)) {
    for (const char letter : o.systems) {
      const GnssSystem system = letter == 'E' ? GnssSystem::kGalileo : GnssSystem::kGps;
      GICI_RETURN_IF_ERROR(generator.combined(system, t, message));
      if (message.num_sats == 0)
        continue;
      auto enc = rtcm3::encode_ssr(message, encoded);
      if (!enc.ok())
        return enc.error().with_context("gici-ssr");
      auto n = rtcm3::frame_message(encoded.payload(), frame);
      if (!n.ok())
        return n.error().with_context("gici-ssr");
      if (std::fwrite(frame.data(), 1, *n, out.get()) != *n)
        return make_error(Errc::kIo, "gici-ssr: {}: write failed", o.output);
      ++summary.messages;
      summary.bytes += *n;
    }
    ++summary.epochs;
    summary.last = t;
  }
  if (std::fclose(out.release()) != 0)
    return make_error(Errc::kIo, "gici-ssr: {}: close failed", o.output);
  const auto& c = generator.counts();
  summary.satellites = c.satellites;
  summary.no_broadcast = c.no_broadcast;
  summary.no_precise = c.no_precise;
  summary.out_of_range = c.out_of_range;
  return summary;
}

}  // namespace gici::ssr_tool
