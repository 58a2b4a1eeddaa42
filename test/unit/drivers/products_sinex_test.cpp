// SINEX SOLUTION/ESTIMATE reader on the truth/ station solutions, and the
// Bias-SINEX reader.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "gici/core/signal_biases.hpp"
#include "gici/products/bias_sinex.hpp"
#include "gici/products/sinex.hpp"
#include "products_test_util.hpp"

namespace gici::products {
namespace {

using test::data_path;
using test::memory_source;
using test::read_text;
using test::replaced;

constexpr const char* kIgs2131 = "truth/igs20P2131_wocov.snx";
constexpr const char* kIgs1565 = "truth/igs10P1565_wocov.snx";
constexpr const char* kJax = "truth/JAX0MGXFIN_20202440000_01D_000_SOL.SNX";
constexpr const char* kNya1Truth = "spp-nya1/truth_NYA1_20240503.txt";

GpsTime gpst(int y, int mo, int d, int h) {
  return GpsTime::from_civil_unchecked(CivilTime{y, mo, d, h, 0, 0});
}

TEST(ProductsSinex, GivenTheIgsWeek2131SolutionWhenReadThenNya1HasItsEstimate) {
  GICI_REQUIRE_DATA(kIgs2131);
  auto snx = read_sinex_file(data_path(kIgs2131));
  ASSERT_TRUE(snx.ok()) << snx.error().message();
  EXPECT_DOUBLE_EQ(snx->version, 2.02);
  EXPECT_EQ(snx->agency, "IGN");
  // SOLUTION/ESTIMATE lines 4616..6300: 1685 parameters, 549 stations and
  // earth orientation / geocentre parameters.
  EXPECT_EQ(snx->estimates.size(), 1685u);
  EXPECT_EQ(snx->stations.size(), 549u);
  const SinexStation* nya1 = snx->find("NYA1");
  ASSERT_NE(nya1, nullptr);
  EXPECT_EQ(nya1->point, "A");
  EXPECT_EQ(nya1->solution, "2");
  // "964 STAX   NYA1  A    2 20:316:43200 m    2  1.20243361306670e+06 1.78006e-04"
  EXPECT_DOUBLE_EQ(nya1->position_m.x(), 1.20243361306670e+06);
  EXPECT_DOUBLE_EQ(nya1->position_m.y(), 2.52632407353539e+05);
  EXPECT_DOUBLE_EQ(nya1->position_m.z(), 6.23777278025849e+06);
  EXPECT_DOUBLE_EQ(nya1->sigma_m.x(), 1.78006e-04);
  EXPECT_EQ(nya1->epoch, gpst(2020, 11, 11, 12));  // 2020 day 316, 43200 s
  EXPECT_FALSE(nya1->velocity_m_per_year.has_value());
  EXPECT_EQ(snx->find("NYA1", "A", "1"), nullptr);
  EXPECT_EQ(snx->find("XXXX"), nullptr);
}

// The NYA1 truth of spp-nya1 is the week-2131 position moved to 2024-05-03
// 12:00 GPST with the velocity from week 1565 to week 2131: redo it.
TEST(ProductsSinex, GivenTwoIgsWeeksWhenNya1IsMovedToTheDataDateThenItMatchesTheTruthFile) {
  GICI_REQUIRE_DATA(kIgs2131);
  GICI_REQUIRE_DATA(kIgs1565);
  GICI_REQUIRE_DATA(kNya1Truth);
  auto a = read_sinex_file(data_path(kIgs1565));
  auto b = read_sinex_file(data_path(kIgs2131));
  ASSERT_TRUE(a.ok()) << a.error().message();
  ASSERT_TRUE(b.ok()) << b.error().message();
  EXPECT_DOUBLE_EQ(a->version, 2.00);
  const SinexStation* old = a->find("NYA1");
  ASSERT_NE(old, nullptr);
  EXPECT_EQ(old->epoch, gpst(2010, 1, 7, 0) + Duration::from_whole_seconds(25908));
  EXPECT_DOUBLE_EQ(old->position_m.x(), .12024337713074908E+7);
  SinexStation moved = *b->find("NYA1");
  const double years = julian_years_between(old->epoch, moved.epoch);
  moved.velocity_m_per_year = (moved.position_m - old->position_m) / years;
  // The truth file's header: -0.01459 0.00722 0.01242 m/yr.
  EXPECT_NEAR(moved.velocity_m_per_year->x(), -0.01459, 0.000005);
  EXPECT_NEAR(moved.velocity_m_per_year->y(), 0.00722, 0.000005);
  EXPECT_NEAR(moved.velocity_m_per_year->z(), 0.01242, 0.000005);
  const Eigen::Vector3d at_date = moved.position_at(gpst(2024, 5, 3, 12));

  std::ifstream truth_file(data_path(kNya1Truth));
  std::string line;
  Eigen::Vector3d truth = Eigen::Vector3d::Zero();
  while (std::getline(truth_file, line)) {
    if (line.empty() || line[0] == '#')
      continue;
    std::istringstream(line) >> truth.x() >> truth.y() >> truth.z();
  }
  ASSERT_GT(truth.norm(), 6e6);
  // The truth file prints 0.1 mm.
  EXPECT_LT((at_date - truth).cwiseAbs().maxCoeff(), 0.0001);
}

TEST(ProductsSinex,
     GivenTheJaxaDailySolutionWhenComparedWithTheIgsWeekThenNya1AgreesToCentimetres) {
  GICI_REQUIRE_DATA(kJax);
  GICI_REQUIRE_DATA(kIgs2131);
  GICI_REQUIRE_DATA(kIgs1565);
  auto jax = read_sinex_file(data_path(kJax));
  ASSERT_TRUE(jax.ok()) << jax.error().message();
  EXPECT_DOUBLE_EQ(jax->version, 2.02);
  EXPECT_EQ(jax->estimates.size(), 405u);
  EXPECT_EQ(jax->stations.size(), 133u);  // and 6 earth orientation parameters
  const SinexStation* nya1 = jax->find("NYA1", "A", "----");
  ASSERT_NE(nya1, nullptr);
  EXPECT_DOUBLE_EQ(nya1->position_m.x(), 1.20243361523303e+06);
  EXPECT_EQ(nya1->epoch, gpst(2020, 8, 31, 0));  // 2020 day 244
  auto a = read_sinex_file(data_path(kIgs1565));
  auto b = read_sinex_file(data_path(kIgs2131));
  ASSERT_TRUE(a.ok() && b.ok());
  SinexStation igs = *b->find("NYA1");
  igs.velocity_m_per_year = (igs.position_m - a->find("NYA1")->position_m) /
                            julian_years_between(a->find("NYA1")->epoch, igs.epoch);
  const double diff = (igs.position_at(nya1->epoch) - nya1->position_m).norm();
  std::printf("NYA1 JAX 2020:244 vs IGS week 2131 moved to that day: %.4f m\n", diff);
  EXPECT_LT(diff, 0.02);
}

TEST(ProductsSinex, GivenVelocitiesWhenReadThenTheStationMovesWithThem) {
  GICI_REQUIRE_DATA(kIgs2131);
  std::string text = read_text(data_path(kIgs2131));
  // Velocity records for NYA1 after its coordinates (as in ITRF/IGS long-term solutions).
  text = replaced(
      text, "   966 STAZ   NYA1  A    2 20:316:43200 m    2  6.23777278025849e+06 6.85607e-04\n",
      "   966 STAZ   NYA1  A    2 20:316:43200 m    2  6.23777278025849e+06 6.85607e-04\n"
      "   967 VELX   NYA1  A    2 20:316:43200 m/y  2 -1.45900000000000e-02 1.00000e-05\n"
      "   968 VELY   NYA1  A    2 20:316:43200 m/y  2  7.22000000000000e-03 1.00000e-05\n"
      "   969 VELZ   NYA1  A    2 20:316:43200 m/y  2  1.24200000000000e-02 1.00000e-05\n");
  auto source = memory_source(text, "vel.snx");
  auto snx = read_sinex(*source);
  ASSERT_TRUE(snx.ok()) << snx.error().message();
  const SinexStation* nya1 = snx->find("NYA1");
  ASSERT_NE(nya1, nullptr);
  ASSERT_TRUE(nya1->velocity_m_per_year.has_value());
  EXPECT_DOUBLE_EQ(nya1->velocity_m_per_year->y(), 7.22e-3);
  // Exactly one Julian year later.
  const GpsTime later = nya1->epoch + Duration::from_seconds(365.25 * 86400.0);
  const Eigen::Vector3d p = nya1->position_at(later);
  EXPECT_NEAR(p.x() - nya1->position_m.x(), -1.459e-2, 1e-9);
  EXPECT_NEAR(p.z() - nya1->position_m.z(), 1.242e-2, 1e-9);
}

TEST(ProductsSinex, GivenBadInputWhenReadThenTheErrorNamesFileLineAndReason) {
  GICI_REQUIRE_DATA(kIgs2131);
  const std::string text = read_text(data_path(kIgs2131));
  struct Case {
    std::string text;
    Errc code;
    std::string message;
  };
  const std::vector<Case> cases = {
      {replaced(text, "%=SNX 2.02", "%=SNY 2.02"), Errc::kParse,
       "edited.snx:1: not a SINEX file: line 1 does not start with '%=SNX'"},
      {replaced(text, "     1 STAX   AB09  A    1 20:316:43200 m    2 -2.58361490947259e+06",
                "     1 STAX   AB09  A    1 20:316:43200 m    2 -2.583614909x7259e+06"),
       Errc::kParse, "edited.snx:4616: bad estimated value '-2.583614909x7259e+06'"},
      {replaced(text, "     2 STAY   AB09  A    1 20:316:43200 m    2 -5.46237001779658e+05",
                "     2 STAY   AB09  A    1 20:399:43200 m    2 -5.46237001779658e+05"),
       Errc::kParse, "edited.snx:4617: bad epoch '20:399:43200'"},
      {replaced(text, "     3 STAZ   AB09  A    1 20:316:43200 m    2  5.78650167543308e+06",
                "     3 STAZ   AB09  A    1 20:316:43200 mm   2  5.78650167543308e+06"),
       Errc::kParse, "edited.snx:4618: STAZ of AB09 in unit 'mm', not m"},
      {replaced(text, "     6 STAZ   ABMF  A    3 20:316:43200 m    2  1.77460487300143e+06",
                "     6 STAY   ABMF  A    3 20:316:43200 m    2  1.77460487300143e+06"),
       Errc::kParse, "edited.snx:4621: STAY of ABMF A 3 given twice"},
      {replaced(text, "-SOLUTION/ESTIMATE", "-SOLUTION/ESTIMATX"), Errc::kParse,
       "edited.snx:6301: block end 'SOLUTION/ESTIMATX' does not match the open block "
       "'SOLUTION/ESTIMATE'"},
      {test::first_lines(text, 5000), Errc::kTruncated,
       "edited.snx:5000: file ends inside block 'SOLUTION/ESTIMATE'"},
  };
  for (const Case& c : cases) {
    auto source = memory_source(c.text, "edited.snx");
    auto snx = read_sinex(*source);
    ASSERT_FALSE(snx.ok()) << c.message;
    EXPECT_EQ(snx.error().code(), c.code) << c.message;
    EXPECT_EQ(snx.error().message(), c.message);
  }
}

// ---------------------------------------------------------------------------
// Bias-SINEX: no real file is in the shared data; this follows the record
// layout of the Bias-SINEX 1.00 description (satellite DSB and OSB, receiver
// DSB, a phase OSB in cycles, an open-ended entry).
// ---------------------------------------------------------------------------
constexpr const char* kBias =
    "%=BIA 1.00 COD 2020:178:00000 COD 2020:177:00000 2020:178:00000 R 00000\n"
    "*-------------------------------------------------------------------------------\n"
    "+BIAS/DESCRIPTION\n"
    " OBSERVATION_SAMPLING                             30\n"
    " TIME_SYSTEM                             G\n"
    "-BIAS/DESCRIPTION\n"
    "+BIAS/SOLUTION\n"
    "*BIAS SVN_ PRN STATION__ OBS1 OBS2 BIAS_START____ BIAS_END______ UNIT "
    "__ESTIMATED_VALUE____ _STD_DEV___\n"
    " DSB  G063 G01           C1C  C1W  2020:177:00000 2020:178:00000 ns   "
    "-0.991400000000000E+00 0.14210E-01\n"
    " DSB  G063 G01           C1C  C1W  2020:178:00000 2020:179:00000 ns   "
    "-0.981400000000000E+00 0.14210E-01\n"
    " OSB  G063 G01           C1C       2020:177:00000 2020:178:00000 ns   "
    " 0.123450000000000E+02 0.10000E-01\n"
    " OSB  G063 G01           L1C       2020:177:00000 2020:178:00000 cyc  "
    " 0.250000000000000E+00 0.10000E-02\n"
    " DSB  E201 E05           C1C  C5Q  2020:177:00000 2020:178:00000 ns   "
    " 0.100000000000000E+01\n"
    " DSB       G   ESBC00DNK C1C  C2W  2020:177:00000 2020:178:00000 ns   "
    " 0.456000000000000E+01 0.12000E+00\n"
    " OSB  G063 G01           C2W       2020:177:00000                ns   "
    "-0.200000000000000E+01 0.10000E-01\n"
    " OSB  G063 G01           C2W       2020:177:43200                ns   "
    "-0.210000000000000E+01 0.10000E-01\n"
    " OSB  L001 L01           C1C       2020:177:00000 2020:178:00000 ns   "
    " 0.100000000000000E+01 0.10000E-01\n"
    "-BIAS/SOLUTION\n"
    "%=ENDBIA\n";

ObservationType obs(std::string_view code) {
  return *parse_observation_type(GnssSystem::kGps, code);
}

TEST(ProductsBiasSinex, GivenDsbAndOsbRecordsWhenReadThenTheyAreFoundByTimeWindow) {
  const std::string text = kBias;
  auto source = memory_source(text, "sample.bia");
  auto file = read_bias_sinex(*source);
  ASSERT_TRUE(file.ok()) << file.error().message();
  EXPECT_DOUBLE_EQ(file->version, 1.00);
  EXPECT_EQ(file->agency, "COD");
  EXPECT_EQ(file->dsb, 4);
  EXPECT_EQ(file->osb, 4);
  EXPECT_EQ(file->unsupported_records, 1);  // the LEO
  const SatId g01 = *parse_sat_id("G01");
  const GpsTime noon177 = GpsTime::from_civil_unchecked(CivilTime{2020, 6, 25, 12, 0, 0});
  const GpsTime noon178 = noon177 + Duration::from_days(1);
  const SignalBias* d = file->biases.satellite_dsb(g01, obs("C1C"), obs("C1W"), noon177);
  ASSERT_NE(d, nullptr);
  EXPECT_DOUBLE_EQ(d->value, -0.9914);
  EXPECT_DOUBLE_EQ(d->value_s(), -0.9914e-9);
  EXPECT_DOUBLE_EQ(d->sigma, 0.01421);
  d = file->biases.satellite_dsb(g01, obs("C1C"), obs("C1W"), noon178);
  ASSERT_NE(d, nullptr);
  EXPECT_DOUBLE_EQ(d->value, -0.9814);
  EXPECT_EQ(
      file->biases.satellite_dsb(g01, obs("C1C"), obs("C1W"), noon178 + Duration::from_days(1)),
      nullptr);
  // The window end is exclusive.
  EXPECT_EQ(file->biases
                .satellite_dsb(g01, obs("C1C"), obs("C1W"),
                               GpsTime::from_civil_unchecked(CivilTime{2020, 6, 26, 0, 0, 0}))
                ->value,
            -0.9814);
  const SignalBias* o = file->biases.satellite_osb(g01, obs("L1C"), noon177);
  ASSERT_NE(o, nullptr);
  EXPECT_EQ(o->unit, BiasUnit::kCycles);
  EXPECT_DOUBLE_EQ(o->value, 0.25);
  // Open-ended entries: the latest start wins.
  EXPECT_DOUBLE_EQ(
      file->biases.satellite_osb(g01, obs("C2W"), noon177 - Duration::from_hours(1))->value, -2.0);
  EXPECT_DOUBLE_EQ(file->biases.satellite_osb(g01, obs("C2W"), noon178)->value, -2.1);
  // Receiver DSB for the whole system; Galileo DSB without a sigma.
  const SignalBias* r =
      file->biases.receiver_dsb("ESBC00DNK", *parse_sat_id("G12"), obs("C1C"), obs("C2W"), noon177);
  ASSERT_NE(r, nullptr);
  EXPECT_DOUBLE_EQ(r->value, 4.56);
  EXPECT_EQ(
      file->biases.receiver_dsb("BRUX00BEL", *parse_sat_id("G12"), obs("C1C"), obs("C2W"), noon177),
      nullptr);
  const SignalBias* e = file->biases.satellite_dsb(
      *parse_sat_id("E05"), *parse_observation_type(GnssSystem::kGalileo, "C1C"),
      *parse_observation_type(GnssSystem::kGalileo, "C5Q"), noon177);
  ASSERT_NE(e, nullptr);
  EXPECT_DOUBLE_EQ(e->sigma, 0.0);
}

TEST(ProductsBiasSinex, GivenASetWhenWrittenAndReadBackThenEveryEntryIsTheSame) {
  const std::string text = kBias;
  auto source = memory_source(text, "sample.bia");
  auto file = read_bias_sinex(*source);
  ASSERT_TRUE(file.ok()) << file.error().message();
  const GpsTime created =
      GpsTime::from_civil_unchecked(CivilTime{2020, 6, 27, 3, 4, 5'000'000'000});
  auto written = format_bias_sinex(file->biases, "GIC", created);
  ASSERT_TRUE(written.ok()) << written.error().message();
  auto again_source = memory_source(*written, "written.bia");
  auto again = read_bias_sinex(*again_source);
  ASSERT_TRUE(again.ok()) << again.error().message() << "\n" << *written;
  EXPECT_EQ(again->agency, "GIC");
  EXPECT_EQ(again->dsb, file->dsb);
  EXPECT_EQ(again->osb, file->osb);
  EXPECT_EQ(again->unsupported_records, 0);
  const auto& a = file->biases.entries();
  const auto& b = again->biases.entries();
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].kind, b[i].kind) << i;
    EXPECT_EQ(a[i].sat, b[i].sat) << i;
    EXPECT_EQ(a[i].station, b[i].station) << i;
    EXPECT_EQ(a[i].obs1, b[i].obs1) << i;
    EXPECT_EQ(a[i].obs2, b[i].obs2) << i;
    EXPECT_EQ(a[i].start, b[i].start) << i;
    EXPECT_EQ(a[i].end, b[i].end) << i;
    EXPECT_EQ(a[i].unit, b[i].unit) << i;
    EXPECT_NEAR(a[i].value, b[i].value, 1e-13 * std::abs(a[i].value)) << i;
    EXPECT_NEAR(a[i].sigma, b[i].sigma, 1e-5 * std::abs(a[i].sigma)) << i;
  }
  // Through a file too.
  const std::string path = ::testing::TempDir() + "/written.bsx";
  ASSERT_TRUE(write_bias_sinex_file(path, file->biases, "GIC", created).ok());
  auto from_file = read_bias_sinex_file(path);
  ASSERT_TRUE(from_file.ok()) << from_file.error().message();
  EXPECT_EQ(from_file->biases.size(), a.size());
  std::remove(path.c_str());
  EXPECT_FALSE(write_bias_sinex_file("/nonexistent/dir/x.bsx", file->biases, "GIC", created).ok());
}

TEST(ProductsBiasSinex, GivenARecordOfAnUnknownSignalWhenReadThenItIsSkippedAndCounted) {
  // "C1Z" is no GPS signal: the record is skipped and counted, the others load.
  const std::string text = replaced(kBias, "L1C       2020:177:00000 2020:178:00000 cyc",
                                    "L1Z       2020:177:00000 2020:178:00000 cyc");
  auto source = memory_source(text, "sample.bia");
  auto file = read_bias_sinex(*source);
  ASSERT_TRUE(file.ok()) << file.error().message();
  EXPECT_EQ(file->unsupported_records, 2);  // the LEO and L1Z
  EXPECT_EQ(file->osb, 3);
  EXPECT_EQ(
      file->biases.satellite_osb(*parse_sat_id("G01"), obs("L1C"),
                                 GpsTime::from_civil_unchecked(CivilTime{2020, 6, 25, 12, 0, 0})),
      nullptr);
}

TEST(ProductsBiasSinex, GivenBadInputWhenReadThenTheErrorNamesFileLineAndReason) {
  const std::string text = kBias;
  struct Case {
    std::string text;
    Errc code;
    std::string message;
  };
  const std::vector<Case> cases = {
      {replaced(text, "%=BIA", "%=BIB"), Errc::kParse,
       "bad.bia:1: not a Bias-SINEX file: line 1 does not start with '%=BIA'"},
      {replaced(text, " DSB  G063 G01           C1C  C1W  2020:177",
                " XSB  G063 G01           C1C  C1W  2020:177"),
       Errc::kParse, "bad.bia:9: unknown bias type 'XSB' (DSB, ISB, OSB)"},
      {replaced(text, "C1C       2020:177:00000 2020:178:00000 ns",
                "C1C  C1W  2020:177:00000 2020:178:00000 ns"),
       Errc::kParse, "bad.bia:11: OSB with OBS2 'C1W': OSB has one observable, DSB and ISB two"},
      {replaced(text, "L1C       2020:177:00000 2020:178:00000 cyc",
                "L1C       2020:177:00000 2020:177:00000 cyc"),
       Errc::kParse, "bad.bia:12: BIAS_END is not after BIAS_START"},
      {replaced(text, "2020:178:00000 2020:179:00000 ns", "2020:178:00000 2020:179:00000 m "),
       Errc::kParse, "bad.bia:10: unknown unit 'm' (ns, cyc)"},
      {replaced(text, "-0.991400000000000E+00", "-0.99140000000x000E+00"), Errc::kParse,
       "bad.bia:9: bad estimated value '-0.99140000000x000E+00'"},
      {replaced(text, " TIME_SYSTEM                             G",
                " TIME_SYSTEM                             Q"),
       Errc::kParse, "bad.bia:5: unknown time system 'Q' (GPS, GLO, GAL, BDT, QZS, IRN, TAI, UTC)"},
      {test::first_lines(text, 12), Errc::kTruncated,
       "bad.bia:12: file ends inside block 'BIAS/SOLUTION'"},
  };
  for (const Case& c : cases) {
    auto source = memory_source(c.text, "bad.bia");
    auto file = read_bias_sinex(*source);
    ASSERT_FALSE(file.ok()) << c.message;
    EXPECT_EQ(file.error().code(), c.code) << c.message;
    EXPECT_EQ(file.error().message(), c.message);
  }
}

}  // namespace
}  // namespace gici::products
