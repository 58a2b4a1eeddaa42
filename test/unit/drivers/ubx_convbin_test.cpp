// UBX decoder on the two real captures, against Debian's convbin (rtklib
// 2.4.3 b34) converting the same files to RINEX 3.04, read back with the
// project's RINEX reader.
//
// Differences from convbin that are kept (see docs/formats.md "u-blox UBX"):
//   - RAWX signals convbin b34 does not know (its table predates the X20
//     sigIds): GPS L5 Q, Galileo E5a Q and E6 B, every BeiDou signal (B3I,
//     B1C, B2a). They are decoded here and counted, not compared.
//   - RAWX carrier phase: convbin drops the phase when cpStdev > 5 (0.02
//     cycles); the decoder keeps it with its sigma. Those cells are counted.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <string>

#include "gici/rinex/nav_reader.hpp"
#include "gici/rinex/obs_reader.hpp"
#include "ubx_test_util.hpp"

namespace gici::ubx::test {
namespace {

struct Compared {
  std::size_t epochs = 0;
  std::size_t signals = 0;            // signals of convbin compared
  std::size_t ours_not_in_rinex = 0;  // our signals convbin does not write
  std::size_t phase_dropped_by_convbin = 0;
  std::size_t ours_not_in_convbin = 0;  // whole epochs
  double max_code_diff_m = 0.0;
  double max_phase_diff_cycles = 0.0;
  double max_doppler_diff_hz = 0.0;
  double max_cn0_diff = 0.0;
};

// Signals convbin b34 maps from RAWX (see the file comment).
bool convbin_knows(SatId sat, SignalCode code) {
  switch (sat.system) {
    case GnssSystem::kGps:
      return code == SignalCode{1, 'C'} || code == SignalCode{2, 'L'};
    case GnssSystem::kGalileo:
      return code == SignalCode{1, 'C'};
    case GnssSystem::kSbas:
      return code == SignalCode{1, 'C'};
    default:
      return false;
  }
}

Compared compare_with_rinex(const std::vector<std::unique_ptr<ObsEpoch>>& ours,
                            const fs::path& rinex_path, bool rawx) {
  Compared c;
  auto reader = rinex::ObsReader::open(rinex_path.string());
  EXPECT_TRUE(reader.ok()) << (reader.ok() ? "" : reader.error().message());
  if (!reader.ok()) {
    return c;
  }
  auto theirs = std::make_unique<ObsEpoch>();
  std::size_t index = 0;
  while (true) {
    auto more = (*reader)->read_epoch(*theirs);
    EXPECT_TRUE(more.ok()) << (more.ok() ? "" : more.error().message());
    if (!more.ok() || !*more) {
      break;
    }
    ++c.epochs;
    if (index >= ours.size()) {
      ADD_FAILURE() << "convbin has more epochs than the decoder (" << ours.size() << ")";
      break;
    }
    // Epochs of ours that convbin does not write (see the LEA-4T test).
    while (index < ours.size() && ours[index]->time < theirs->time) {
      ++index;
      ++c.ours_not_in_convbin;
    }
    if (index >= ours.size()) {
      ADD_FAILURE() << "convbin epoch after the decoder's last";
      break;
    }
    const ObsEpoch& mine = *ours[index++];
    EXPECT_EQ(mine.time, theirs->time) << "epoch " << index;
    // Satellites convbin writes: those with a signal it knows.
    std::size_t my_sats = 0;
    for (const SatObs& sat : mine.view()) {
      bool known = false;
      for (const SignalObs& sig : sat.view()) {
        if (!rawx || convbin_knows(sat.sat, sig.code)) {
          known = true;
        } else {
          ++c.ours_not_in_rinex;
        }
      }
      my_sats += known ? 1 : 0;
    }
    EXPECT_EQ(my_sats, theirs->num_sats) << "epoch " << index;
    for (const SatObs& tsat : theirs->view()) {
      const SatObs* msat = mine.find(tsat.sat);
      EXPECT_NE(msat, nullptr) << "epoch " << index << " " << to_rinex(tsat.sat).view();
      if (msat == nullptr) {
        continue;
      }
      for (const SignalObs& t : tsat.view()) {
        const SignalObs* m = msat->find(t.code);
        EXPECT_NE(m, nullptr) << to_rinex(tsat.sat).view() << " band " << int(t.code.band);
        if (m == nullptr) {
          continue;
        }
        ++c.signals;
        EXPECT_EQ(m->has(SignalObs::kHasCode), t.has(SignalObs::kHasCode))
            << "epoch " << index << " " << to_rinex(tsat.sat).view();
        if (t.has(SignalObs::kHasCode) && m->has(SignalObs::kHasCode)) {
          c.max_code_diff_m =
              std::max(c.max_code_diff_m, std::abs(m->pseudorange_m - t.pseudorange_m));
        }
        if (t.has(SignalObs::kHasPhase)) {
          EXPECT_TRUE(m->has(SignalObs::kHasPhase));
          c.max_phase_diff_cycles =
              std::max(c.max_phase_diff_cycles, std::abs(m->carrier_cycles - t.carrier_cycles));
        } else if (m->has(SignalObs::kHasPhase)) {
          // convbin b34 drops RAWX phase with cpStdev > 5 (0.02 cycles).
          EXPECT_TRUE(rawx && m->phase_sigma_cycles > 0.0201F)
              << "epoch " << index << " " << to_rinex(tsat.sat).view() << " phase sigma "
              << m->phase_sigma_cycles;
          ++c.phase_dropped_by_convbin;
        }
        EXPECT_EQ(m->has(SignalObs::kHasDoppler), t.has(SignalObs::kHasDoppler));
        if (t.has(SignalObs::kHasDoppler)) {
          c.max_doppler_diff_hz =
              std::max(c.max_doppler_diff_hz, std::abs(m->doppler_hz - t.doppler_hz));
        }
        if (t.has(SignalObs::kHasCn0)) {
          c.max_cn0_diff =
              std::max(c.max_cn0_diff, std::abs(static_cast<double>(m->cn0_dbhz - t.cn0_dbhz)));
        }
      }
    }
  }
  EXPECT_EQ(index, ours.size()) << "the decoder has more epochs than convbin";
  return c;
}

TEST(UbxConvbin, GivenTheGinsWalkRawxCaptureThenEveryEpochAndSignalMatchesConvbin) {
  if (!fs::exists(kWalk)) {
    GTEST_SKIP() << "real data folder missing: " << kGinsWalkDir;
  }
  const auto convbin = run_convbin(kWalk, "walk");
  if (!convbin) {
    GTEST_SKIP() << "convbin (Debian package rtklib) not installed";
  }
  const auto d = decode_bytes(read_bytes(kWalk));
  EXPECT_EQ(d->framer.frames, 536u + 536u + 2328u);
  // The capture interleaves NMEA sentences ($GNRMC, $GNGGA, ...) with UBX:
  // every byte outside the UBX frames is theirs (checked by hand), none is a
  // corrupt frame.
  EXPECT_EQ(d->framer.dropped_bytes, 136199u);
  EXPECT_EQ(d->framer.checksum_failures, 0u);
  EXPECT_EQ(d->framer.oversize, 0u);
  EXPECT_EQ(d->framer.bytes_fed, d->framer.frame_bytes + d->framer.dropped_bytes);
  EXPECT_EQ(d->stats.rawx_epochs, 536u);
  EXPECT_EQ(d->stats.unknown_signals, 0u);
  EXPECT_EQ(d->stats.unknown_satellites, 0u);
  ASSERT_EQ(d->out.epochs.size(), 536u);
  const Compared c = compare_with_rinex(d->out.epochs, convbin->obs, true);
  EXPECT_EQ(c.epochs, 536u);
  EXPECT_EQ(c.ours_not_in_convbin, 0u);
  EXPECT_LE(c.max_code_diff_m, 0.0005 + 1e-9);
  EXPECT_LE(c.max_phase_diff_cycles, 0.0005 + 1e-9);
  EXPECT_LE(c.max_doppler_diff_hz, 0.0005 + 1e-6);
  EXPECT_EQ(c.max_cn0_diff, 0.0);
  std::printf(
      "gins-walk: %zu epochs, %zu signals equal convbin's; %zu signals convbin does not "
      "write; %zu phases convbin drops (cpStdev > 5)\n",
      c.epochs, c.signals, c.ours_not_in_rinex, c.phase_dropped_by_convbin);
  EXPECT_GT(c.signals, 10000u);
}

TEST(UbxConvbin, GivenTheLea4tRawCaptureThenEveryEpochAndSignalMatchesConvbin) {
  if (!fs::exists(kLea4t)) {
    GTEST_SKIP() << "real data folder missing: " << kStreamsDir;
  }
  const auto convbin = run_convbin(kLea4t, "lea4t");
  if (!convbin) {
    GTEST_SKIP() << "convbin (Debian package rtklib) not installed";
  }
  const auto d = decode_bytes(read_bytes(kLea4t));
  EXPECT_EQ(d->stats.raw_epochs, 242u);
  EXPECT_EQ(d->framer.frames, 242u + 842u);
  // NMEA sentences between the UBX frames.
  EXPECT_EQ(d->framer.dropped_bytes, 152284u);
  EXPECT_EQ(d->framer.checksum_failures, 0u);
  ASSERT_EQ(d->out.epochs.size(), 242u);
  const Compared c = compare_with_rinex(d->out.epochs, convbin->obs, false);
  // convbin writes no observations for the first five RXM-RAW epochs
  // (05:59:24.999 - 05:59:28.999 GPST, before the capture's first complete
  // SFRB set); from 05:59:29.999 on every epoch is written and equal.
  EXPECT_EQ(c.epochs, 237u);
  EXPECT_EQ(c.ours_not_in_convbin, 5u);
  EXPECT_LE(c.max_code_diff_m, 0.0005 + 1e-9);
  EXPECT_LE(c.max_phase_diff_cycles, 0.0005 + 1e-9);
  EXPECT_LE(c.max_doppler_diff_hz, 0.0005 + 1e-6);
  EXPECT_EQ(c.max_cn0_diff, 0.0);
  std::printf(
      "LEA-4T: %zu epochs, %zu signals equal convbin's; framer %llu frames, %llu dropped "
      "bytes\n",
      c.epochs, c.signals, static_cast<unsigned long long>(d->framer.frames),
      static_cast<unsigned long long>(d->framer.dropped_bytes));
}

}  // namespace
}  // namespace gici::ubx::test
