// The broadcast ephemerides an estimator knows, and the choice of one for a
// satellite at a time.
//
// Capacity is fixed at construction (per satellite, for every satellite of
// every system), so adding an ephemeris on the firmware's receive path and
// selecting one per measurement never allocate. A store built for a whole
// day of a navigation file uses a larger capacity.
//
// Selection (select()): among the healthy ephemerides of the satellite whose
// reference time is within the system's validity window of t, the one with
// the nearest reference time; ties go to the later issue. Galileo I/NAV and
// F/NAV records carry different clock parameters (E1/E5b and E1/E5a
// ionosphere-free clocks): the caller says which one it wants, the other is
// used only when that one is absent.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "gici/core/gnss_nav.hpp"
#include "gici/core/ids.hpp"
#include "gici/core/result.hpp"
#include "gici/core/time.hpp"

namespace gici::gnss {

// Largest |t - toe| at which a broadcast ephemeris is used, by system (s):
// GPS/QZSS: half the 4-hour curve fit; Galileo: 4 h (SISA is given for that
// validity); BeiDou: 2 h (hourly uploads); GLONASS: 30 min (t_b every 30
// min); SBAS: 6 min; NavIC: 2 h. Selection allows kValidityMargin_s more,
// so that the signal travel time (~0.07 s) and receivers whose epochs sit a
// few seconds off the hour do not lose an ephemeris exactly at its edge.
double ephemeris_validity_s(GnssSystem system) noexcept;
inline constexpr double kValidityMargin_s = 60.0;

enum class GalileoNav : std::uint8_t { kInav, kFnav };

struct StoreCounts {
  std::uint64_t added = 0;
  std::uint64_t duplicates = 0;  // same satellite, source and reference time already held
  std::uint64_t evicted = 0;     // the oldest dropped to make room
  std::uint64_t rejected = 0;    // invalid satellite
};

class EphemerisStore {
 public:
  // per_satellite: how many ephemerides of each kind are kept per satellite
  // (1..1024).
  explicit EphemerisStore(std::size_t per_satellite = 4);

  Status add(const KeplerEphemeris& eph) noexcept;
  Status add(const GlonassEphemeris& eph) noexcept;
  Status add(const SbasEphemeris& eph) noexcept;
  // Adds everything of a file; counts duplicates and evictions.
  void add_all(const NavData& nav) noexcept;

  // nullptr when the satellite has no usable ephemeris at t (kNotFound).
  [[nodiscard]] const KeplerEphemeris* select_kepler(
      SatId sat, GpsTime t, GalileoNav galileo = GalileoNav::kInav) const noexcept;
  // The ephemeris a correction refers to by its issue of data: among the
  // healthy Kepler ephemerides of the satellite whose `iode` (GPS/QZSS IODE,
  // Galileo IODnav, BeiDou AODE) equals iod and whose reference time is
  // within the validity window of t, the nearest (Galileo: the wanted
  // source first, as select_kepler()). nullptr when none matches.
  [[nodiscard]] const KeplerEphemeris* select_kepler_iod(
      SatId sat, int iod, GpsTime t, GalileoNav galileo = GalileoNav::kInav) const noexcept;
  [[nodiscard]] const GlonassEphemeris* select_glonass(SatId sat, GpsTime t) const noexcept;
  [[nodiscard]] const SbasEphemeris* select_sbas(SatId sat, GpsTime t) const noexcept;

  // GLONASS frequency channel of a satellite from its latest ephemeris.
  [[nodiscard]] std::optional<int> glonass_channel(SatId sat) const noexcept;

  [[nodiscard]] const StoreCounts& counts() const noexcept { return counts_; }
  [[nodiscard]] std::size_t size() const noexcept;

 private:
  template <typename Eph>
  struct Slots {
    std::vector<Eph> items;  // kMaxSatellites * per_satellite, allocated once
    std::vector<std::uint16_t> used;
  };
  template <typename Eph>
  Status add_to(Slots<Eph>& slots, const Eph& eph) noexcept;

  std::size_t per_satellite_;
  Slots<KeplerEphemeris> kepler_;
  Slots<GlonassEphemeris> glonass_;
  Slots<SbasEphemeris> sbas_;
  StoreCounts counts_;
};

}  // namespace gici::gnss
