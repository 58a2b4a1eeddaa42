// gici-pos --mode ppp through the pipeline (tools/pos) on ppp-esbc: the
// options as the command line gives them (--exclude-file with the data set's
// list, --antex with the satellite and receiver antennas), the header's ARP
// height and the receiver antenna taken up, and the errors of bad settings.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <string>

#include "gici/core/geodesy.hpp"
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

}  // namespace
}  // namespace gici
