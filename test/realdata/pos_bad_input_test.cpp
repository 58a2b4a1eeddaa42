// gici-pos on real data made bad on purpose: a navigation file without one
// satellite's ephemerides, epochs with too few satellites, and a base that
// shares no satellite with the rover. Each must give counted, flagged epochs
// in the run summary: no crash, no epoch lost without a reason.
#include <gtest/gtest.h>

#include <filesystem>
#include <memory>
#include <string>

#include <unistd.h>

#include "gici/core/constants.hpp"
#include "gici/rinex/nav_reader.hpp"
#include "gici/rinex/obs_reader.hpp"
#include "gici/rinex/writer.hpp"
#include "gici/solution/pos_file.hpp"
#include "pos_pipeline.hpp"

namespace gici {
namespace {

const std::string kNya1 = std::string(GICI_SHARED_DATA_DIR) + "/spp-nya1/";
const std::string kKamakura = std::string(GICI_SHARED_DATA_DIR) + "/rtk-kamakura/";

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          ("gici_bad_input_" + std::to_string(::getpid()) + "_" + name))
      .string();
}

std::size_t index_of(gnss::SppReject r) {
  return static_cast<std::size_t>(r);
}
std::size_t index_of(gnss::SppStatus s) {
  return static_cast<std::size_t>(s);
}

// Every epoch is either solved or counted under one reason.
void expect_every_epoch_accounted(const pos::RunSummary& s) {
  std::uint64_t unsolved = s.no_base_epoch;
  for (std::size_t i = 1; i < s.by_status.size(); ++i)
    unsolved += s.by_status[i];
  EXPECT_EQ(s.solutions + unsolved, s.epochs);
  EXPECT_EQ(s.solutions, s.by_status[0]);
}

TEST(PosBadInput, GivenNavFileWithoutOneSatelliteWhenSolvedThenItsEpochsCountNoEphemeris) {
  if (!std::filesystem::exists(kNya1 + "NYA100NOR_S_20241240000_01D_GN.rnx.gz"))
    GTEST_SKIP() << "spp-nya1 data absent: " << kNya1;
  auto nav = rinex::read_nav_file(kNya1 + "NYA100NOR_S_20241240000_01D_GN.rnx.gz");
  ASSERT_TRUE(nav.ok());
  const SatId removed{GnssSystem::kGps, 5};
  NavData thinned = nav->data;
  std::erase_if(thinned.kepler, [&](const KeplerEphemeris& e) { return e.sat == removed; });
  ASSERT_LT(thinned.kepler.size(), nav->data.kepler.size());
  const std::string nav_path = temp_path("nav_without_G05.rnx");
  ASSERT_TRUE(rinex::write_nav_file(nav_path, thinned).ok());

  // Epochs in which G05 was observed with an L1 pseudorange, above the mask or not.
  auto reader = rinex::ObsReader::open(kNya1 + "NYA100NOR_S_20241240000_01D_30S_MO.crx.gz");
  ASSERT_TRUE(reader.ok());
  auto epoch = std::make_unique<ObsEpoch>();
  std::uint64_t observed = 0;
  while (*(*reader)->read_epoch(*epoch)) {
    const SatObs* s = epoch->find(removed);
    if (s != nullptr && s->find(SignalCode{1, 'C'}) != nullptr)
      ++observed;
  }
  ASSERT_GT(observed, 100U);

  pos::PosOptions o;
  o.inputs = {kNya1 + "NYA100NOR_S_20241240000_01D_30S_MO.crx.gz", nav_path};
  o.output = temp_path("nav_without_G05.pos");
  o.spp.systems.fill(false);
  o.spp.systems[static_cast<std::size_t>(GnssSystem::kGps)] = true;
  auto summary = pos::run(o);
  ASSERT_TRUE(summary.ok()) << summary.error().message();
  std::filesystem::remove(nav_path);
  std::filesystem::remove(o.output);
  EXPECT_EQ(summary->epochs, 2880U);
  expect_every_epoch_accounted(*summary);
  // Each of those epochs flags G05 (and nothing else lacks an ephemeris).
  EXPECT_EQ(summary->rejects[index_of(gnss::SppReject::kNoEphemeris)], observed);
  EXPECT_EQ(summary->epochs_with_reject[index_of(gnss::SppReject::kNoEphemeris)], observed);
  EXPECT_GT(summary->solutions, 2800U);  // the others still carry the solution
  const std::string text = pos::format_summary(*summary, o);
  EXPECT_NE(text.find(fmt::format("no valid ephemeris: {} (in {} epochs)", observed, observed)),
            std::string::npos)
      << text;
}

TEST(PosBadInput, GivenTooFewSatellitesWhenSolvedThenEpochsFlaggedAndListed) {
  if (!std::filesystem::exists(kNya1 + "NYA100NOR_S_20241240000_01D_GN.rnx.gz"))
    GTEST_SKIP() << "spp-nya1 data absent: " << kNya1;
  pos::PosOptions o;
  o.inputs = {kNya1 + "NYA100NOR_S_20241240000_01D_30S_MO.crx.gz",
              kNya1 + "NYA100NOR_S_20241240000_01D_GN.rnx.gz"};
  o.output = temp_path("too_few.pos");
  o.spp.systems.fill(false);
  o.spp.systems[static_cast<std::size_t>(GnssSystem::kGps)] = true;
  // GPS above 35 deg at 79 N: often fewer than the four unknowns.
  o.spp.elevation_mask_rad = 35.0 * kDegToRad;
  auto summary = pos::run(o);
  ASSERT_TRUE(summary.ok()) << summary.error().message();
  auto file = solution::read_pos_file(o.output);
  ASSERT_TRUE(file.ok());
  std::filesystem::remove(o.output);
  const std::uint64_t too_few = summary->by_status[index_of(gnss::SppStatus::kTooFewSatellites)];
  EXPECT_GT(too_few, 50U);
  EXPECT_LT(too_few, summary->epochs);
  expect_every_epoch_accounted(*summary);
  EXPECT_EQ(file->solutions.size(), summary->solutions);
  ASSERT_EQ(summary->first_unsolved.size(), pos::RunSummary::kMaxListedUnsolved);
  const std::string text = pos::format_summary(*summary, o);
  EXPECT_NE(text.find(fmt::format("epochs not solved, too few satellites: {}", too_few)),
            std::string::npos)
      << text;
  EXPECT_NE(text.find("unsolved epoch 2024/05/03"), std::string::npos) << text;
}

TEST(PosBadInput, GivenBaseWithNoCommonSatelliteWhenRtdThenEveryEpochFlagged) {
  if (!std::filesystem::exists(kKamakura + "3034265G.21O"))
    GTEST_SKIP() << "rtk-kamakura data absent: " << kKamakura;
  // The base keeps only its QZSS satellites; the rover uses GPS and Galileo.
  auto reader = rinex::ObsReader::open(kKamakura + "3034265G.21O");
  ASSERT_TRUE(reader.ok());
  const std::string base_path = temp_path("base_qzss_only.obs");
  {
    auto writer = rinex::ObsWriter::create(base_path, (*reader)->header());
    ASSERT_TRUE(writer.ok());
    auto epoch = std::make_unique<ObsEpoch>();
    while (*(*reader)->read_epoch(*epoch)) {
      std::uint16_t kept = 0;
      for (std::uint16_t i = 0; i < epoch->num_sats; ++i) {
        if (epoch->sats[i].sat.system == GnssSystem::kQzss)
          epoch->sats[kept++] = epoch->sats[i];
      }
      epoch->num_sats = kept;
      ASSERT_TRUE((*writer)->write_epoch(*epoch).ok());
    }
    ASSERT_TRUE((*writer)->close().ok());
  }
  pos::PosOptions o;
  o.mode = pos::Mode::kRtd;
  o.inputs = {kKamakura + "SEPT265G.21O", base_path, kKamakura + "SEPT2650.21P"};
  o.output = temp_path("no_common.pos");
  o.base_position = Eigen::Vector3d(-3959400.631, 3385704.533, 3667523.111);
  o.spp.systems.fill(false);
  o.spp.systems[static_cast<std::size_t>(GnssSystem::kGps)] = true;
  o.spp.systems[static_cast<std::size_t>(GnssSystem::kGalileo)] = true;
  auto summary = pos::run(o);
  std::filesystem::remove(base_path);
  std::filesystem::remove(o.output);
  ASSERT_TRUE(summary.ok()) << summary.error().message();
  EXPECT_GT(summary->epochs, 300U);
  EXPECT_EQ(summary->solutions, 0U);
  expect_every_epoch_accounted(*summary);
  EXPECT_EQ(
      summary->by_status[index_of(gnss::SppStatus::kTooFewSatellites)] + summary->no_base_epoch,
      summary->epochs);
  EXPECT_EQ(summary->epochs_with_reject[index_of(gnss::SppReject::kNoBaseSignal)],
            summary->epochs - summary->no_base_epoch);
  const std::string text = pos::format_summary(*summary, o);
  EXPECT_NE(text.find("no base pseudorange on the same signal"), std::string::npos) << text;
}

}  // namespace
}  // namespace gici
