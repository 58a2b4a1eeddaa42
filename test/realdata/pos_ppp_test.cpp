// gici-pos --mode ppp through the pipeline (tools/pos) on ppp-esbc: the
// options as the command line gives them (--exclude-file with the data set's
// list, --antex with the satellite and receiver antennas), the header's ARP
// height and the receiver antenna taken up, and the errors of bad settings.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include "gici/core/geodesy.hpp"
#include "gici/estimator/gnss/ssr_generator.hpp"
#include "gici/products/antex.hpp"
#include "gici/products/clock_file.hpp"
#include "gici/products/sp3.hpp"
#include "gici/rinex/nav_reader.hpp"
#include "gici/rtcm3/encode.hpp"
#include "gici/solution/pos_file.hpp"
#include "pos_config.hpp"
#include "pos_pipeline.hpp"

namespace gici {
namespace {

const std::string kData = std::string(GICI_SHARED_DATA_DIR) + "/ppp-esbc/";
const std::string kExcluded = kData + "gps_prn_excluded_2020177.txt";

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("gici_pos_ppp_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

pos::PosArgs ppp_args(const std::string& output) {
  pos::PosArgs a;
  a.mode = "ppp";
  a.static_rover = true;
  a.systems = "G";
  a.elevation_mask_deg = 10.0;
  a.exclude_file = kExcluded;
  a.sp3 = kData + "GRG0MGXFIN_20201760000_01D_15M_ORB.SP3.gz," + kData +
          "GRG0MGXFIN_20201770000_01D_15M_ORB.SP3.gz";
  a.clk = kData + "GRG0MGXFIN_20201770000_01D_30S_CLK.CLK.gz";
  a.antex = kData + "sat_rcv_igs05subset_2020177.atx";
  a.coordinates = "xyz";
  a.output = output;
  a.inputs = kData + "ESBC00DNK_R_20201770000_01D_30S_MO.rnx.gz," + kData +
             "ESBC00DNK_R_20201770000_01D_MN.rnx.gz";
  return a;
}

class PosPpp : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!std::filesystem::exists(kExcluded))
      GTEST_SKIP() << "ppp-esbc data absent: " << kData;
  }
};

TEST_F(PosPpp, GivenTheExcludedListFileWhenReadThenItsThirteenSatellitesAreLeftOut) {
  auto o = pos::to_options(ppp_args("unused.pos"));
  ASSERT_TRUE(o.ok()) << o.error().message();
  ASSERT_EQ(o->excluded.size(), 13u);
  EXPECT_EQ(o->excluded.front(), (SatId{GnssSystem::kGps, 1}));
  EXPECT_EQ(o->excluded.back(), (SatId{GnssSystem::kGps, 32}));
  EXPECT_EQ(o->mode, pos::Mode::kPpp);
  EXPECT_FALSE(o->ppp.kinematic);
  EXPECT_TRUE(o->ppp.use_gps);
  EXPECT_FALSE(o->ppp.use_galileo);
}

TEST_F(PosPpp, GivenABadExcludedListWhenReadThenTheErrorNamesTheFileAndTheItem) {
  const std::string bad = temp_path("bad_list.txt");
  {
    std::FILE* f = std::fopen(bad.c_str(), "wb");
    ASSERT_NE(f, nullptr);
    std::fputs("G01 G03,\nX99 G05\n", f);
    std::fclose(f);
  }
  pos::PosArgs a = ppp_args("unused.pos");
  a.exclude_file = bad;
  auto o = pos::to_options(a);
  ASSERT_FALSE(o.ok());
  EXPECT_NE(o.error().message().find(bad), std::string::npos) << o.error().message();
  EXPECT_NE(o.error().message().find("'X99'"), std::string::npos) << o.error().message();
  std::filesystem::remove(bad);

  a.exclude_file = temp_path("does_not_exist.txt");
  o = pos::to_options(a);
  ASSERT_FALSE(o.ok());
  EXPECT_EQ(o.error().code(), Errc::kIo);
  EXPECT_NE(o.error().message().find("cannot open"), std::string::npos);
}

TEST_F(PosPpp, GivenNoClockFileWhenRunThenTheErrorSaysWhatPppNeeds) {
  pos::PosArgs a = ppp_args(temp_path("no_clock.pos"));
  a.clk.clear();
  auto o = pos::to_options(a);
  ASSERT_TRUE(o.ok());
  auto s = pos::run(*o);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message().find("--mode ppp needs precise orbits and clocks"),
            std::string::npos)
      << s.error().message();
}

TEST_F(PosPpp, GivenTheStaticDayWhenRunThenArpAndReceiverAntennaAreAppliedAndThePosIsWritten) {
  const std::string out = temp_path("static.pos");
  auto o = pos::to_options(ppp_args(out));
  ASSERT_TRUE(o.ok()) << o.error().message();
  auto s = pos::run(*o);
  ASSERT_TRUE(s.ok()) << s.error().message();
  EXPECT_EQ(s->epochs, 2880u);
  EXPECT_GT(s->solutions, 2700u);
  EXPECT_EQ(s->receiver_antenna.substr(0, 12), "ASH701945E_M");
  EXPECT_EQ(s->ppp.no_antenna, 0u);
  const std::string summary = pos::format_summary(*s, *o);
  EXPECT_NE(summary.find("ppp: static (GPS)"), std::string::npos) << summary;
  auto file = solution::read_pos_file(out);
  ASSERT_TRUE(file.ok()) << file.error().message();
  ASSERT_EQ(file->solutions.size(), s->solutions);
  EXPECT_EQ(file->solutions.back().quality, SolutionQuality::kPpp);
  const Eigen::Vector3d derived(3582104.7297, 532590.1589, 5232755.0686);
  const Eigen::Vector3d enu = ecef_to_enu_vector(file->solutions.back().position_ecef_m - derived,
                                                 ecef_to_geodetic(derived));
  // The filter's own test (ppp_esbc_test.cpp) measures E 1.5, N 1.1, U 7.5 cm;
  // without the 0.216 m ARP the height would be 21.6 cm off, without the
  // receiver PCO (~10 cm up) about as much.
  EXPECT_LT(enu.head<2>().norm(), 0.025);
  EXPECT_NEAR(enu.z(), 0.075, 0.02);
  std::filesystem::remove(out);
}

// GPS SSR every 5 s from the same products (as gici-ssr writes them), the
// whole day, into an RTCM 3 file; false when something failed.
bool write_ssr_file(const std::string& path) {
  PreciseOrbit orbit;
  PreciseClock clock;
  if (!products::read_sp3_file(kData + "GRG0MGXFIN_20201760000_01D_15M_ORB.SP3.gz", orbit).ok() ||
      !products::read_sp3_file(kData + "GRG0MGXFIN_20201770000_01D_15M_ORB.SP3.gz", orbit).ok() ||
      !products::read_clock_file(kData + "GRG0MGXFIN_20201770000_01D_30S_CLK.CLK.gz", clock).ok())
    return false;
  orbit.finalize();
  clock.finalize();
  auto atx = products::read_antex_file(kData + "sat_rcv_igs05subset_2020177.atx");
  auto nav = rinex::read_nav_file(kData + "ESBC00DNK_R_20201770000_01D_MN.rnx.gz");
  if (!atx.ok() || !nav.ok())
    return false;
  gnss::EphemerisStore store(256);
  store.add_all(nav->data);
  const gnss::PreciseStates precise(orbit, &clock, &atx->antennas, &store,
                                    {gnss::MissingAntenna::kNoOffset, 0.01});
  gnss::SsrGenerator generator(store, precise);
  std::ofstream out(path, std::ios::binary);
  const GpsTime day = GpsTime::from_civil_unchecked(CivilTime{2020, 6, 25, 0, 0, 0});
  auto message = std::make_unique<SsrMessage>();
  rtcm3::EncodedMessage encoded;
  std::array<std::uint8_t, rtcm3::kMaxFrameBytes> frame{};
  for (int k = 0; k < 17280; ++k) {
    if (!generator.combined(GnssSystem::kGps, day + Duration::from_seconds(5.0 * k), *message)
             .ok() ||
        !rtcm3::encode_ssr(*message, encoded).ok())
      return false;
    auto n = rtcm3::frame_message(encoded.payload(), frame);
    if (!n.ok())
      return false;
    out.write(reinterpret_cast<const char*>(frame.data()), static_cast<std::streamsize>(*n));
  }
  return static_cast<bool>(out);
}

// Broadcast + SSR generated from the products gives the products' solution:
// the SSR states equal SP3 + ANTEX to 0.3 mm (ssr_esbc_test.cpp).
TEST_F(PosPpp, GivenSsrFromTheProductsWhenTheStaticDayIsRunThenItEqualsTheSp3Run) {
  const std::string ssr_file = temp_path("ssr5.rtcm3");
  ASSERT_TRUE(write_ssr_file(ssr_file));
  const std::string out_sp3 = temp_path("sp3.pos");
  const std::string out_ssr = temp_path("ssr.pos");
  auto o = pos::to_options(ppp_args(out_sp3));
  ASSERT_TRUE(o.ok()) << o.error().message();
  auto with_sp3 = pos::run(*o);
  ASSERT_TRUE(with_sp3.ok()) << with_sp3.error().message();
  pos::PosOptions ssr_options = *o;
  ssr_options.output = out_ssr;
  ssr_options.sp3.clear();
  ssr_options.clock.clear();
  ssr_options.ssr = {ssr_file};
  auto with_ssr = pos::run(ssr_options);
  ASSERT_TRUE(with_ssr.ok()) << with_ssr.error().message();
  const std::string summary = pos::format_summary(*with_ssr, ssr_options);
  // 17280 messages: those after the last epoch (23:59:30) are never needed.
  EXPECT_NE(summary.find("ssr: 1 files, 17275 messages (0 decode errors"), std::string::npos)
      << summary;
  EXPECT_NE(summary.find("0 no ephemeris of the IOD"), std::string::npos) << summary;
  EXPECT_EQ(with_ssr->solutions, with_sp3->solutions);
  auto a = solution::read_pos_file(out_sp3);
  auto b = solution::read_pos_file(out_ssr);
  ASSERT_TRUE(a.ok() && b.ok());
  ASSERT_EQ(a->solutions.size(), b->solutions.size());
  double max_m = 0.0;
  for (std::size_t i = 0; i < a->solutions.size(); ++i)
    max_m =
        std::max(max_m, (a->solutions[i].position_ecef_m - b->solutions[i].position_ecef_m).norm());
  std::printf("static day, SSR against SP3: final %.4f m, largest %.4f m\n",
              (a->solutions.back().position_ecef_m - b->solutions.back().position_ecef_m).norm(),
              max_m);
  EXPECT_LT((a->solutions.back().position_ecef_m - b->solutions.back().position_ecef_m).norm(),
            0.005);
  EXPECT_LT(max_m, 0.05);

  // --ssr replaces --sp3/--clk: both together are refused.
  pos::PosOptions both = *o;
  both.ssr = {ssr_file};
  auto refused = pos::run(both);
  ASSERT_FALSE(refused.ok());
  EXPECT_NE(refused.error().message().find("in place of --sp3 and --clk"), std::string::npos)
      << refused.error().message();
  std::filesystem::remove(ssr_file);
  std::filesystem::remove(out_sp3);
  std::filesystem::remove(out_ssr);
}

}  // namespace
}  // namespace gici
