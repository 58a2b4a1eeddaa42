// PPP (estimator/gnss ppp.hpp) on ppp-esbc: ESBC00DNK 2020-06-25, 24 h at
// 30 s, GPS L1/L2 of the 18 satellites with an ANTEX calibration
// (gps_prn_excluded_2020177.txt left out), GRG0MGXFIN final SP3 (days 176 and
// 177) and 30 s clocks, receiver antenna ASH701945E_M SCIS with the header's
// 0.2160 m ARP height.
//
// References:
//   - the README's DERIVED static position (RTKLIB 24 h static PPP, GPS
//     subset) 3582104.7297 532590.1589 5232755.0686; RTKLIB's kinematic PPP
//     of the same subset: 3D RMS 0.58 m at 10 deg, 2.35 m at 15 deg;
//   - Debian's rnx2rtkp (rtklib 2.4.3 b34) static PPP of the same files with
//     the solid earth tide applied (pos1-tidecorr=on, ionosphere-free,
//     est-ztd, 10 deg, forward; tools/bench/ppp-esbc writes that
//     configuration): 3582104.7657 532590.1896 5232755.1510 at 23:59:30. The
//     DERIVED reference was made without the tide: it is the mean-tide
//     position, about 6 cm below the conventional tide-free one at this
//     latitude (IERS Conventions 2010 eq. 7.14a, permanent part
//     -0.1206 P2(sin lat) m radially); this filter gives tide-free positions.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "gici/core/alloc_counter.hpp"
#include "gici/core/geodesy.hpp"
#include "gici/estimator/gnss/ephemeris_store.hpp"
#include "gici/estimator/gnss/ppp.hpp"
#include "gici/products/antex.hpp"
#include "gici/products/clock_file.hpp"
#include "gici/products/sp3.hpp"
#include "gici/rinex/obs_reader.hpp"

namespace gici {
namespace {

const std::string kData = std::string(GICI_SHARED_DATA_DIR) + "/ppp-esbc/";
const std::string kObs = kData + "ESBC00DNK_R_20201770000_01D_30S_MO.rnx.gz";
const std::string kSp3Day176 = kData + "GRG0MGXFIN_20201760000_01D_15M_ORB.SP3.gz";
const std::string kSp3Day177 = kData + "GRG0MGXFIN_20201770000_01D_15M_ORB.SP3.gz";
const std::string kClk = kData + "GRG0MGXFIN_20201770000_01D_30S_CLK.CLK.gz";
const std::string kAtx = kData + "sat_rcv_igs05subset_2020177.atx";
const char* const kExcluded[] = {"G01", "G03", "G04", "G06", "G08", "G09", "G10",
                                 "G18", "G24", "G26", "G27", "G30", "G32"};

const Eigen::Vector3d kDerived(3582104.7297, 532590.1589, 5232755.0686);
const Eigen::Vector3d kRtklibTide(3582104.7657, 532590.1896, 5232755.1510);

struct Products {
  PreciseOrbit orbit;
  PreciseClock clock;
  AntennaSet antennas;
};

struct PppRun {
  std::vector<GpsTime> time;
  std::vector<Eigen::Vector3d> enu;  // about kDerived
  gnss::PppCounters counters;
  std::uint64_t allocations_after_first_hour = 0;
  int epochs_counted = 0;
};

class PppEsbc : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!std::filesystem::exists(kObs) || !std::filesystem::exists(kClk))
      return;
    products_ = std::make_unique<Products>();
    ASSERT_TRUE(products::read_sp3_file(kSp3Day176, products_->orbit).ok());
    ASSERT_TRUE(products::read_sp3_file(kSp3Day177, products_->orbit).ok());
    products_->orbit.finalize();
    auto clk = products::read_clock_file(kClk, products_->clock);
    ASSERT_TRUE(clk.ok()) << clk.error().message();
    products_->clock.finalize();
    auto atx = products::read_antex_file(kAtx);
    ASSERT_TRUE(atx.ok()) << atx.error().message();
    products_->antennas = std::move(atx->antennas);
  }
  static void TearDownTestSuite() { products_.reset(); }
  void SetUp() override {
    if (!products_)
      GTEST_SKIP() << "ppp-esbc data absent: " << kData;
  }

  // galileo: GPS subset + every Galileo satellite, at its centre of mass
  // (the ANTEX subset has no Galileo entry).
  // solid_tide false: no solid earth tide, the convention of the DERIVED
  // reference.
  static PppRun run(bool kinematic, double mask_deg, bool galileo = false, bool solid_tide = true) {
    PppRun out;
    gnss::PreciseStatesOptions precise;
    if (galileo)
      precise.missing_antenna = gnss::MissingAntenna::kNoOffset;
    const gnss::PreciseStates states(products_->orbit, &products_->clock, &products_->antennas,
                                     nullptr, precise);
    auto reader = rinex::ObsReader::open(kObs);
    EXPECT_TRUE(reader.ok());
    if (!reader.ok())
      return out;
    const StationInfo& station = (*reader)->header().station;
    gnss::PppConfig config;
    config.kinematic = kinematic;
    config.use_galileo = galileo;
    config.solid_tide = solid_tide;
    config.elevation_mask_rad = mask_deg * kDegToRad;
    config.arp_enu_m =
        Eigen::Vector3d(station.antenna_delta_hen_m[1], station.antenna_delta_hen_m[2],
                        station.antenna_delta_hen_m[0]);
    config.receiver_antenna = products_->antennas.receiver_by_name(station.antenna_type, true);
    EXPECT_NE(config.receiver_antenna, nullptr) << station.antenna_type;
    config.satellite_antennas = &products_->antennas;
    auto solver = gnss::PppSolver::create(config, states);
    EXPECT_TRUE(solver.ok());
    if (!solver.ok())
      return out;
    EXPECT_TRUE(station.approx_position_ecef_m.has_value());
    const auto& a = *station.approx_position_ecef_m;
    const Eigen::Vector3d approx(a[0], a[1], a[2]);
    std::vector<SatId> excluded;
    for (const char* s : kExcluded)
      excluded.push_back(*parse_sat_id(s));
    const Geodetic ref = ecef_to_geodetic(kDerived);
    auto epoch = std::make_unique<ObsEpoch>();
    out.time.reserve(3000);
    out.enu.reserve(3000);
    GpsTime first{};
    bool have_first = false;
    for (;;) {
      auto more = (*reader)->read_epoch(*epoch);
      EXPECT_TRUE(more.ok());
      if (!more.ok() || !*more)
        break;
      std::uint16_t kept = 0;
      for (std::uint16_t i = 0; i < epoch->num_sats; ++i) {
        const GnssSystem system = epoch->sats[i].sat.system;
        if (!(system == GnssSystem::kGps || (galileo && system == GnssSystem::kGalileo)) ||
            std::find(excluded.begin(), excluded.end(), epoch->sats[i].sat) != excluded.end())
          continue;
        epoch->sats[kept++] = epoch->sats[i];
      }
      epoch->num_sats = kept;
      if (!have_first) {
        first = epoch->time;
        have_first = true;
      }
      const bool count = (epoch->time - first).to_seconds() > 3600.0;
      alloc::Mark mark;
      auto sol = (*solver)->update(*epoch, approx);
      if (count) {
        out.allocations_after_first_hour += mark.thread_allocations();
        ++out.epochs_counted;
      }
      EXPECT_TRUE(sol.ok());
      if (sol.ok() && sol->ok()) {
        out.time.push_back(sol->time);
        out.enu.push_back(ecef_to_enu_vector(sol->position_ecef_m - kDerived, ref));
      }
    }
    out.counters = (*solver)->counters();
    return out;
  }

  static double rms_3d(const PppRun& r) {
    double s = 0.0;
    for (const auto& e : r.enu)
      s += e.squaredNorm();
    return std::sqrt(s / static_cast<double>(r.enu.size()));
  }
  // Seconds from the first solution until the horizontal error stays below
  // `limit` to the end (negative: never).
  static double convergence_s(const PppRun& r, double limit) {
    for (std::size_t i = r.enu.size(); i-- > 0;) {
      if (r.enu[i].head<2>().norm() >= limit)
        return i + 1 < r.enu.size() ? (r.time[i + 1] - r.time.front()).to_seconds() : -1.0;
    }
    return 0.0;
  }

  // Seconds from the first solution to the first epoch from which the
  // horizontal error stays below `limit` for `hold_s` (negative: never), as
  // gici-eval's "reached".
  static double reached_s(const PppRun& r, double limit, double hold_s) {
    std::size_t run = 0;
    for (std::size_t i = 0; i < r.enu.size(); ++i) {
      if (r.enu[i].head<2>().norm() >= limit) {
        run = i + 1;
      } else if ((r.time[i] - r.time[run]).to_seconds() >= hold_s) {
        return (r.time[run] - r.time.front()).to_seconds();
      }
    }
    return -1.0;
  }

  static std::unique_ptr<Products> products_;
};
std::unique_ptr<Products> PppEsbc::products_;

TEST_F(PppEsbc, GivenTheStatic24hDayWhenSolvedThenItAgreesWithRtklibAndTheDerivedReference) {
  const PppRun r = run(false, 10.0);
  ASSERT_GT(r.enu.size(), 2700u);
  const Eigen::Vector3d last = r.enu.back();
  const Geodetic ref = ecef_to_geodetic(kDerived);
  const Eigen::Vector3d rtklib = ecef_to_enu_vector(kRtklibTide - kDerived, ref);
  const double sin_lat = std::sin(ref.lat_rad);
  const double permanent_tide_up = 0.1206 * (1.5 * sin_lat * sin_lat - 0.5);
  std::printf(
      "static 24 h: final ENU vs DERIVED %.4f %.4f %.4f m (RTKLIB with tide %.4f %.4f %.4f; "
      "permanent tide %.4f m); horizontal < 10 cm after %.0f s, < 5 cm after %.0f s\n",
      last.x(), last.y(), last.z(), rtklib.x(), rtklib.y(), rtklib.z(), permanent_tide_up,
      convergence_s(r, 0.10), convergence_s(r, 0.05));
  // Against rnx2rtkp (ionosphere-free, tide on): measured 1.9 cm (mostly
  // the height, 1.6 cm).
  EXPECT_LT((last - rtklib).norm(), 0.025);
  // Against the DERIVED reference: horizontal 1.9 cm measured; the height
  // less the permanent tide (the reference is a mean-tide position) 1.25 cm.
  EXPECT_LT(last.head<2>().norm(), 0.025);
  EXPECT_LT(std::abs(last.z() - permanent_tide_up), 0.025);
  // Converged: horizontal below 5 cm to the end after 48 min (measured).
  const double c5 = convergence_s(r, 0.05);
  EXPECT_GE(c5, 0.0);
  EXPECT_LT(c5, 3600.0);
  // The filter allocates nothing per epoch in steady state.
  EXPECT_GT(r.epochs_counted, 2000);
  if (alloc::hook_installed()) {
    EXPECT_EQ(r.allocations_after_first_hour, 0u);
  }
  EXPECT_EQ(r.counters.no_antenna, 0u);  // the excluded list matches the ANTEX subset
}

// The DERIVED reference was made without the solid tide; solved the same way,
// the final static position must be within the 2 cm of it.
TEST_F(PppEsbc,
       GivenTheStatic24hDayWithoutTheTideWhenSolvedThenItIsWithinTwoCentimetresOfTheReference) {
  const PppRun r = run(false, 10.0, false, false);
  ASSERT_GT(r.enu.size(), 2700u);
  const Eigen::Vector3d last = r.enu.back();
  std::printf("static 24 h without the tide: final ENU vs DERIVED %.4f %.4f %.4f m (%.4f m)\n",
              last.x(), last.y(), last.z(), last.norm());
  // Measured 1.5 cm (E 1.2, N -0.9, U -0.1 cm).
  EXPECT_LT(last.norm(), 0.02);
}

TEST_F(PppEsbc, GivenKinematicAtTenDegreesWhenSolvedThenTheRmsBeatsRtklib) {
  const PppRun r = run(true, 10.0);
  ASSERT_GT(r.enu.size(), 2700u);
  const double rms = rms_3d(r);
  const double reached = reached_s(r, 0.10, 600.0);
  std::printf(
      "kinematic 10 deg: %zu solutions, 3D RMS %.3f m (RTKLIB 0.58 m); horizontal below 10 cm "
      "for 10 min from %.0f s\n",
      r.enu.size(), rms, reached);
  // Measured 0.346 m.
  EXPECT_LT(rms, 0.42);
  // Measured 3390 s (rnx2rtkp on the same files: 7290 s, tools/bench/ppp-esbc).
  EXPECT_GE(reached, 0.0);
  EXPECT_LT(reached, 3600.0);
}

TEST_F(PppEsbc, GivenKinematicAtFifteenDegreesWhenSolvedThenTheRmsBeatsRtklib) {
  const PppRun r = run(true, 15.0);
  ASSERT_GT(r.enu.size(), 2400u);
  const double rms = rms_3d(r);
  std::printf("kinematic 15 deg: %zu solutions, 3D RMS %.3f m (RTKLIB 2.35 m)\n", r.enu.size(),
              rms);
  // Measured 0.694 m.
  EXPECT_LT(rms, 0.85);
}

// Galileo E1/E5a added to the GPS subset. The Galileo satellites have no
// ANTEX entry here and are used at their centre of mass: the offset is mostly
// radial and nearly common to all of them, so the Galileo receiver clock
// takes most of it.
TEST_F(PppEsbc, GivenGpsAndGalileoKinematicWhenSolvedThenItConvergesBelowTenCentimetres) {
  const PppRun r = run(true, 10.0, true);
  ASSERT_GT(r.enu.size(), 2800u);
  const double rms = rms_3d(r);
  const double c10 = convergence_s(r, 0.10);
  std::printf(
      "kinematic GPS+Galileo 10 deg: %zu solutions, 3D RMS %.3f m, horizontal < 10 cm "
      "after %.0f s, < 5 cm after %.0f s\n",
      r.enu.size(), rms, c10, convergence_s(r, 0.05));
  // Measured 0.113 m and 300 s.
  EXPECT_LT(rms, 0.14);
  EXPECT_GE(c10, 0.0);
  EXPECT_LT(c10, 900.0);
  EXPECT_EQ(r.allocations_after_first_hour, 0u);
}

}  // namespace
}  // namespace gici
