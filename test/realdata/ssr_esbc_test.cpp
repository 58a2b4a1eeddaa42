// Broadcast + SSR against the SP3 product on the real ephemerides of ppp-esbc
// (DOY 177 2020): SSR corrections are generated from the GRG0MGXFIN products
// (ssr_generator.hpp) every 5 s and every 60 s, encoded as RTCM 1060/1243,
// framed, decoded by the stream decoder and fed to SsrStates; at every 30 s
// epoch the corrected broadcast state is compared with SP3 + ANTEX (the
// ionosphere-free antenna phase centre the RTCM corrections refer to) and the
// RINEX clock, and so is the broadcast state alone. The ANTEX subset holds 18
// GPS satellites and no Galileo ones: those satellites are compared at their
// centre of mass on both sides (MissingAntenna::kNoOffset).
// Figures in docs/benchmarks.md ("SSR from the products on ppp-esbc").
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "gici/core/constants.hpp"
#include "gici/estimator/gnss/broadcast_orbit.hpp"
#include "gici/estimator/gnss/ephemeris_store.hpp"
#include "gici/estimator/gnss/precise_orbit.hpp"
#include "gici/estimator/gnss/ssr_generator.hpp"
#include "gici/estimator/gnss/ssr_states.hpp"
#include "gici/products/antex.hpp"
#include "gici/products/clock_file.hpp"
#include "gici/products/sp3.hpp"
#include "gici/rinex/nav_reader.hpp"
#include "gici/rtcm3/decoder.hpp"
#include "gici/rtcm3/encode.hpp"
#include "gici/rtcm3/framer.hpp"

namespace gici {
namespace {

const std::string kData = std::string(GICI_SHARED_DATA_DIR) + "/ppp-esbc/";
const std::string kSp3Day176 = kData + "GRG0MGXFIN_20201760000_01D_15M_ORB.SP3.gz";
const std::string kSp3Day177 = kData + "GRG0MGXFIN_20201770000_01D_15M_ORB.SP3.gz";
const std::string kClk = kData + "GRG0MGXFIN_20201770000_01D_30S_CLK.CLK.gz";
const std::string kAtx = kData + "sat_rcv_igs05subset_GR_2020177.atx";
const std::string kNav = kData + "ESBC00DNK_R_20201770000_01D_MN.rnx.gz";

const GpsTime kDay = GpsTime::from_civil_unchecked(CivilTime{2020, 6, 25, 0, 0, 0});

struct Products {
  PreciseOrbit orbit;
  PreciseClock clock;
  AntennaSet antennas;
  gnss::EphemerisStore store{256};
};

struct Stat {
  double sum2[3] = {0, 0, 0};  // radial, along, cross
  double sum2_3d = 0.0;
  double max_3d = 0.0;
  double clock_sum2 = 0.0;
  double clock_max = 0.0;
  long n = 0;
  void add(const Eigen::Vector3d& rac, double clock_m) {
    for (int k = 0; k < 3; ++k)
      sum2[k] += rac(k) * rac(k);
    sum2_3d += rac.squaredNorm();
    max_3d = std::max(max_3d, rac.norm());
    clock_sum2 += clock_m * clock_m;
    clock_max = std::max(clock_max, std::abs(clock_m));
    ++n;
  }
  double rms(int k) const { return std::sqrt(sum2[k] / static_cast<double>(n)); }
  double rms_3d() const { return std::sqrt(sum2_3d / static_cast<double>(n)); }
  double clock_rms() const { return std::sqrt(clock_sum2 / static_cast<double>(n)); }
};

struct SsrRun {
  Stat ssr[2];        // GPS, Galileo
  Stat broadcast[2];  // the same epochs and satellites
  gnss::SsrCounts counts;
  gnss::SsrGeneratorCounts generated;
  std::uint64_t frames = 0;
  std::uint64_t decode_errors = 0;
};

// Frames -> decoder -> SsrStates.
struct Stream : rtcm3::FrameSink, rtcm3::DecoderHandler {
  explicit Stream(gnss::SsrStates& s) : decoder(rtcm3::DecoderConfig{kDay, "ssr"}), ssr(&s) {}
  void on_frame(const rtcm3::Frame& f) override {
    ++frames;
    if (!decoder.decode(f.payload, *this).ok())
      ++errors;
  }
  void on_ssr(const SsrMessage& m) override { ssr->add(m); }
  rtcm3::Decoder decoder;
  gnss::SsrStates* ssr;
  std::uint64_t frames = 0;
  std::uint64_t errors = 0;
};

class SsrEsbc : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!std::filesystem::exists(kSp3Day177))
      return;
    p_ = std::make_unique<Products>();
    ASSERT_TRUE(products::read_sp3_file(kSp3Day176, p_->orbit).ok());
    ASSERT_TRUE(products::read_sp3_file(kSp3Day177, p_->orbit).ok());
    p_->orbit.finalize();
    ASSERT_TRUE(products::read_clock_file(kClk, p_->clock).ok());
    p_->clock.finalize();
    auto atx = products::read_antex_file(kAtx);
    ASSERT_TRUE(atx.ok()) << atx.error().message();
    p_->antennas = std::move(atx->antennas);
    auto nav = rinex::read_nav_file(kNav);
    ASSERT_TRUE(nav.ok()) << nav.error().message();
    p_->store.add_all(nav->data);
  }
  static void TearDownTestSuite() { p_.reset(); }
  void SetUp() override {
    if (!p_)
      GTEST_SKIP() << "ppp-esbc data absent: " << kData;
  }

  static gnss::PreciseStates precise() {
    return gnss::PreciseStates(p_->orbit, &p_->clock, &p_->antennas, &p_->store,
                               {gnss::MissingAntenna::kNoOffset, 0.01});
  }

  // SSR epochs 1 s past every multiple of interval_s (so that the 30 s
  // epochs see corrections interval_s - 1 s old at most), over [from, to).
  static SsrRun run(double interval_s, GpsTime from, GpsTime to) {
    SsrRun out;
    const gnss::PreciseStates truth = precise();
    gnss::SsrGeneratorOptions gen_options;
    gen_options.interval_s = interval_s;
    gnss::SsrGenerator generator(p_->store, truth, gen_options);
    gnss::SsrStatesOptions options;
    options.missing_antenna = gnss::MissingAntenna::kNoOffset;
    gnss::SsrStates ssr(p_->store, &p_->antennas, options);
    Stream stream(ssr);
    rtcm3::Framer framer;
    SsrMessage message;
    rtcm3::EncodedMessage encoded;
    std::array<std::uint8_t, rtcm3::kMaxFrameBytes> frame{};
    const auto sats = p_->orbit.satellites();
    const Duration step = Duration::from_seconds(interval_s);
    GpsTime next_eval = from;
    for (GpsTime t_ssr = from + Duration::from_seconds(1.0); t_ssr < to; t_ssr = t_ssr + step) {
      for (const GnssSystem system : {GnssSystem::kGps, GnssSystem::kGalileo}) {
        EXPECT_TRUE(generator.combined(system, t_ssr, message).ok());
        const Status enc = rtcm3::encode_ssr(message, encoded);
        EXPECT_TRUE(enc.ok()) << enc.error().message();
        auto n = rtcm3::frame_message(encoded.payload(), frame);
        EXPECT_TRUE(n.ok());
        framer.feed(std::span<const std::uint8_t>(frame.data(), *n), stream);
      }
      // The 30 s epochs before the next SSR epoch.
      const GpsTime next_ssr = t_ssr + step;
      for (; next_eval < next_ssr && next_eval < to;
           next_eval = next_eval + Duration::from_seconds(30.0)) {
        if (next_eval < t_ssr)
          continue;
        for (const SatId sat : sats) {
          const int sys = sat.system == GnssSystem::kGps       ? 0
                          : sat.system == GnssSystem::kGalileo ? 1
                                                               : -1;
          if (sys < 0)
            continue;
          const auto bands = gnss::ssr_if_bands(sat.system);
          auto ref = truth.antenna_state(sat, next_eval, bands[0], bands[1]);
          auto corrected = ssr.corrected_state(sat, next_eval);
          const KeplerEphemeris* eph =
              p_->store.select_kepler(sat, next_eval, gnss::GalileoNav::kInav);
          if (!ref.ok() || !corrected.ok() || eph == nullptr)
            continue;
          auto bc = gnss::satellite_state(*eph, next_eval);
          if (!bc.ok())
            continue;
          const auto add = [&](Stat& s, const gnss::SatState& st) {
            s.add(gnss::ssr_ecef_to_rac(ref->position_m, ref->velocity_m_s,
                                        st.position_m - ref->position_m),
                  kSpeedOfLight_m_s * (st.clock_s - ref->clock_s));
          };
          add(out.ssr[sys], *corrected);
          add(out.broadcast[sys], *bc);
        }
      }
    }
    out.counts = ssr.counts();
    out.generated = generator.counts();
    out.frames = stream.frames;
    out.decode_errors = stream.errors;
    return out;
  }

  static void print(const char* name, const Stat& s) {
    std::printf(
        "%-22s n %6ld  R %.2f A %.2f C %.2f  3D rms %.2f max %.2f  clock rms %.2f max %.2f mm\n",
        name, s.n, 1e3 * s.rms(0), 1e3 * s.rms(1), 1e3 * s.rms(2), 1e3 * s.rms_3d(), 1e3 * s.max_3d,
        1e3 * s.clock_rms(), 1e3 * s.clock_max);
  }

  static std::unique_ptr<Products> p_;
};
std::unique_ptr<Products> SsrEsbc::p_;

TEST_F(SsrEsbc, GivenSsrEvery5sFromTheProductsWhenAppliedThenMillimetresFromSp3) {
  const SsrRun r = run(5.0, kDay, kDay + Duration::from_hours(24.0));
  print("GPS broadcast+SSR 5 s", r.ssr[0]);
  print("GPS broadcast", r.broadcast[0]);
  print("GAL broadcast+SSR 5 s", r.ssr[1]);
  print("GAL broadcast", r.broadcast[1]);
  std::printf(
      "frames %lu decode errors %lu  generated sats %lu no_broadcast %lu no_precise %lu "
      "out_of_range %lu\n",
      r.frames, r.decode_errors, r.generated.satellites, r.generated.no_broadcast,
      r.generated.no_precise, r.generated.out_of_range);
  EXPECT_EQ(r.decode_errors, 0u);
  EXPECT_EQ(r.frames, 2u * 17280u);
  EXPECT_EQ(r.counts.no_iod_match, 0u);
  // Satellites that leave the generated messages (set, or lose their
  // broadcast ephemeris) keep their last correction, which then ages out:
  // those lookups are kNotFound and counted as stale, never used.
  std::printf("stale orbit %lu clock %lu\n", r.counts.stale_orbit, r.counts.stale_clock);
  EXPECT_GT(r.ssr[0].n, 50000);  // 2880 epochs x ~21 GPS satellites
  EXPECT_GT(r.ssr[1].n, 50000);
  // Bound from the fields: rounding leaves at most 0.05 / 0.2 / 0.2 mm
  // (radial / along / cross) plus half the rate resolution x 4 s (0.002 /
  // 0.008 / 0.008 mm), i.e. 0.30 mm 3D at most and 0.17 mm RMS for uniform
  // rounding; the linear model over 4 s adds far less (the broadcast -
  // precise difference changes over hours). Clock: 0.05 mm + 0.002 mm.
  for (int sys = 0; sys < 2; ++sys) {
    EXPECT_LT(r.ssr[sys].rms_3d(), 0.25e-3) << sys;
    EXPECT_LT(r.ssr[sys].max_3d, 0.35e-3) << sys;
    EXPECT_LT(r.ssr[sys].clock_rms(), 0.05e-3) << sys;
    EXPECT_LT(r.ssr[sys].clock_max, 0.06e-3) << sys;
  }
  // The broadcast orbits alone are metre-level (GPS 1.26 m 3D RMS).
  EXPECT_GT(r.broadcast[0].rms_3d(), 0.5);
  EXPECT_LT(r.broadcast[0].rms_3d(), 3.0);
  EXPECT_GT(r.broadcast[1].rms_3d(), 0.5);
}

TEST_F(SsrEsbc, GivenSsrEvery60sFromTheProductsWhenAppliedThenCentimetresFromSp3) {
  const SsrRun r = run(60.0, kDay, kDay + Duration::from_hours(24.0));
  print("GPS broadcast+SSR 60 s", r.ssr[0]);
  print("GAL broadcast+SSR 60 s", r.ssr[1]);
  EXPECT_EQ(r.decode_errors, 0u);
  // A correction up to 59 s old can outlive its ephemeris' validity window
  // where the navigation file has no newer issue (Galileo gaps of hours):
  // refused and counted, a few in 10^3 lookups.
  std::printf("no IOD match %lu\n", r.counts.no_iod_match);
  EXPECT_LT(r.counts.no_iod_match, 600u);
  EXPECT_GT(r.ssr[0].n, 50000);
  // Ages of 29 and 59 s: the linear orbit model still holds to a millimetre
  // (measured: GPS 0.4 mm, Galileo 1.1 mm 3D RMS), the linear clock does
  // not: GPS clocks wander by centimetres in a minute (19 mm RMS, 0.54 m
  // at most), Galileo's passive masers less (2 mm RMS). Bounds: 2x measured.
  EXPECT_LT(r.ssr[0].rms_3d(), 1e-3);
  EXPECT_LT(r.ssr[1].rms_3d(), 2.5e-3);
  EXPECT_LT(r.ssr[0].clock_rms(), 40e-3);
  EXPECT_LT(r.ssr[1].clock_rms(), 5e-3);
  EXPECT_GT(r.ssr[0].clock_rms(), 1e-3);  // a minute is too long for GPS clocks
}

// A correction refers to one issue of the ephemeris: applied to another one
// it would be wrong by the difference of the two broadcast orbits. The store
// refuses it (kNotFound, counted) rather than use the newer ephemeris.
TEST_F(SsrEsbc, GivenACorrectionOfOneIssueWhenOnlyTheNewerIssueIsHeldThenRefusedAndCounted) {
  const gnss::PreciseStates truth = precise();
  gnss::SsrGenerator generator(p_->store, truth);
  const GpsTime t = kDay + Duration::from_hours(12.0) + Duration::from_seconds(1.0);
  SsrMessage message;
  ASSERT_TRUE(generator.combined(GnssSystem::kGps, t, message).ok());
  ASSERT_GT(message.num_sats, 20);
  int checked = 0;
  double min_wrong_m = 1e9;
  for (std::size_t i = 0; i < message.num_sats; ++i) {
    const SatId sat = message.sats[i].sat;
    const KeplerEphemeris* a = p_->store.select_kepler(sat, t);
    const KeplerEphemeris* b = p_->store.select_kepler(sat, t + Duration::from_hours(2.0));
    ASSERT_NE(a, nullptr);
    ASSERT_EQ(static_cast<std::uint32_t>(a->iode), message.sats[i].iod);
    if (b == nullptr || b->iode == a->iode)
      continue;
    gnss::EphemerisStore newer_only(4);
    ASSERT_TRUE(newer_only.add(*b).ok());
    gnss::SsrStates ssr(newer_only, &p_->antennas);
    ssr.add(message);
    const auto before = ssr.counts().no_iod_match;
    auto state = ssr.corrected_state(sat, t + Duration::from_seconds(2.0));
    ASSERT_FALSE(state.ok()) << fmt::format("{}", sat);
    EXPECT_EQ(state.error().code(), Errc::kNotFound);
    EXPECT_EQ(ssr.counts().no_iod_match, before + 1);
    // What using it would have done: B's orbit - A's correction.
    auto bs = gnss::satellite_state(*b, t);
    ASSERT_TRUE(bs.ok());
    const SsrSatellite& c = message.sats[i];
    const Eigen::Vector3d wrong =
        bs->position_m -
        gnss::ssr_rac_to_ecef(bs->position_m, bs->velocity_m_s,
                              Eigen::Vector3d(c.orbit_m[0], c.orbit_m[1], c.orbit_m[2]));
    const auto bands = gnss::ssr_if_bands(sat.system);
    auto ref = truth.antenna_state(sat, t, bands[0], bands[1]);
    ASSERT_TRUE(ref.ok());
    min_wrong_m = std::min(min_wrong_m, (wrong - ref->position_m).norm());
    ++checked;
  }
  std::printf("satellites checked %d, smallest error of the mismatched use %.3f m\n", checked,
              min_wrong_m);
  EXPECT_GT(checked, 10);
  EXPECT_GT(min_wrong_m, 1e-3);  // far beyond the 0.3 mm of the matched use
}

}  // namespace
}  // namespace gici
