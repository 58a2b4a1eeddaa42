#include "gici/estimator/gnss/ephemeris_store.hpp"

#include <algorithm>
#include <cmath>

namespace gici::gnss {
namespace {

GpsTime reference_time(const KeplerEphemeris& e) noexcept {
  return e.toe;
}
GpsTime reference_time(const GlonassEphemeris& e) noexcept {
  return e.toe;
}
GpsTime reference_time(const SbasEphemeris& e) noexcept {
  return e.t0;
}

int source_key(const KeplerEphemeris& e) noexcept {
  return static_cast<int>(e.source);
}
int source_key(const GlonassEphemeris&) noexcept {
  return 0;
}
int source_key(const SbasEphemeris&) noexcept {
  return 0;
}

int issue(const KeplerEphemeris& e) noexcept {
  return e.iode;
}
int issue(const GlonassEphemeris& e) noexcept {
  return e.iode;
}
int issue(const SbasEphemeris& e) noexcept {
  return e.iodn;
}

SatId sat_of(const KeplerEphemeris& e) noexcept {
  return e.sat;
}
SatId sat_of(const GlonassEphemeris& e) noexcept {
  return e.sat;
}
SatId sat_of(const SbasEphemeris& e) noexcept {
  return e.sat;
}

// The best of a satellite's slots at t for which `accept` holds, or nullptr.
template <typename Eph, typename Accept>
const Eph* nearest(const Eph* first, std::size_t count, GpsTime t, double validity_s,
                   Accept accept) noexcept {
  const Eph* best = nullptr;
  double best_dt = 0.0;
  for (std::size_t i = 0; i < count; ++i) {
    const Eph& e = first[i];
    if (e.health != 0 || !accept(e))
      continue;
    const double dt = std::abs((t - reference_time(e)).to_seconds());
    if (dt > validity_s + kValidityMargin_s)
      continue;
    if (best == nullptr || dt < best_dt ||
        (dt == best_dt && reference_time(e) > reference_time(*best))) {
      best = &e;
      best_dt = dt;
    }
  }
  return best;
}

}  // namespace

double ephemeris_validity_s(GnssSystem system) noexcept {
  switch (system) {
    case GnssSystem::kGps:
    case GnssSystem::kQzss:
      return 7200.0;
    case GnssSystem::kGalileo:
      return 14400.0;
    case GnssSystem::kBeidou:
      return 7200.0;
    case GnssSystem::kGlonass:
      return 1800.0;
    case GnssSystem::kSbas:
      return 360.0;
    case GnssSystem::kNavic:
      return 7200.0;
  }
  return 0.0;
}

EphemerisStore::EphemerisStore(std::size_t per_satellite)
    : per_satellite_(std::clamp<std::size_t>(per_satellite, 1, 1024)) {
  const std::size_t n = static_cast<std::size_t>(kMaxSatellites) * per_satellite_;
  kepler_.items.resize(n);
  glonass_.items.resize(n);
  sbas_.items.resize(n);
  kepler_.used.assign(kMaxSatellites, 0);
  glonass_.used.assign(kMaxSatellites, 0);
  sbas_.used.assign(kMaxSatellites, 0);
}

template <typename Eph>
Status EphemerisStore::add_to(Slots<Eph>& slots, const Eph& eph) noexcept {
  const int index = sat_index(sat_of(eph));
  if (index < 0) {
    ++counts_.rejected;
    return make_error(Errc::kInvalidArgument, "ephemeris store: invalid satellite {}", sat_of(eph));
  }
  Eph* first = slots.items.data() + static_cast<std::size_t>(index) * per_satellite_;
  std::uint16_t& used = slots.used[static_cast<std::size_t>(index)];
  for (std::size_t i = 0; i < used; ++i) {
    if (source_key(first[i]) == source_key(eph) &&
        reference_time(first[i]) == reference_time(eph)) {
      if (issue(first[i]) == issue(eph)) {
        ++counts_.duplicates;
      } else {
        first[i] = eph;  // a new upload for the same reference time
        ++counts_.added;
      }
      return Status::success();
    }
  }
  if (used < per_satellite_) {
    first[used++] = eph;
  } else {
    Eph* oldest = first;
    for (std::size_t i = 1; i < used; ++i) {
      if (reference_time(first[i]) < reference_time(*oldest))
        oldest = &first[i];
    }
    if (reference_time(eph) < reference_time(*oldest)) {
      ++counts_.evicted;  // older than everything held: it is the one dropped
      return Status::success();
    }
    *oldest = eph;
    ++counts_.evicted;
  }
  ++counts_.added;
  return Status::success();
}

Status EphemerisStore::add(const KeplerEphemeris& eph) noexcept {
  return add_to(kepler_, eph);
}
Status EphemerisStore::add(const GlonassEphemeris& eph) noexcept {
  return add_to(glonass_, eph);
}
Status EphemerisStore::add(const SbasEphemeris& eph) noexcept {
  return add_to(sbas_, eph);
}

void EphemerisStore::add_all(const NavData& nav) noexcept {
  for (const auto& e : nav.kepler)
    (void)add(e);
  for (const auto& e : nav.glonass)
    (void)add(e);
  for (const auto& e : nav.sbas)
    (void)add(e);
}

const KeplerEphemeris* EphemerisStore::select_kepler(SatId sat, GpsTime t,
                                                     GalileoNav galileo) const noexcept {
  const int index = sat_index(sat);
  if (index < 0)
    return nullptr;
  const std::size_t at = static_cast<std::size_t>(index);
  const KeplerEphemeris* first = kepler_.items.data() + at * per_satellite_;
  const std::size_t count = kepler_.used[at];
  const double validity = ephemeris_validity_s(sat.system);
  if (sat.system != GnssSystem::kGalileo)
    return nearest(first, count, t, validity, [](const KeplerEphemeris&) { return true; });
  const NavSource wanted =
      galileo == GalileoNav::kInav ? NavSource::kGalileoInav : NavSource::kGalileoFnav;
  const KeplerEphemeris* preferred = nearest(
      first, count, t, validity, [wanted](const KeplerEphemeris& e) { return e.source == wanted; });
  if (preferred != nullptr)
    return preferred;
  return nearest(first, count, t, validity, [](const KeplerEphemeris&) { return true; });
}

const KeplerEphemeris* EphemerisStore::select_kepler_iod(SatId sat, int iod, GpsTime t,
                                                         GalileoNav galileo) const noexcept {
  const int index = sat_index(sat);
  if (index < 0)
    return nullptr;
  const std::size_t at = static_cast<std::size_t>(index);
  const KeplerEphemeris* first = kepler_.items.data() + at * per_satellite_;
  const std::size_t count = kepler_.used[at];
  const double validity = ephemeris_validity_s(sat.system);
  const auto same_issue = [iod](const KeplerEphemeris& e) { return e.iode == iod; };
  if (sat.system == GnssSystem::kGalileo) {
    const NavSource wanted =
        galileo == GalileoNav::kInav ? NavSource::kGalileoInav : NavSource::kGalileoFnav;
    const KeplerEphemeris* preferred =
        nearest(first, count, t, validity,
                [&](const KeplerEphemeris& e) { return same_issue(e) && e.source == wanted; });
    if (preferred != nullptr)
      return preferred;
  }
  return nearest(first, count, t, validity, same_issue);
}

const GlonassEphemeris* EphemerisStore::select_glonass(SatId sat, GpsTime t) const noexcept {
  const int index = sat_index(sat);
  if (index < 0 || sat.system != GnssSystem::kGlonass)
    return nullptr;
  const std::size_t at = static_cast<std::size_t>(index);
  return nearest(glonass_.items.data() + at * per_satellite_, glonass_.used[at], t,
                 ephemeris_validity_s(GnssSystem::kGlonass),
                 [](const GlonassEphemeris&) { return true; });
}

const SbasEphemeris* EphemerisStore::select_sbas(SatId sat, GpsTime t) const noexcept {
  const int index = sat_index(sat);
  if (index < 0 || sat.system != GnssSystem::kSbas)
    return nullptr;
  const std::size_t at = static_cast<std::size_t>(index);
  return nearest(sbas_.items.data() + at * per_satellite_, sbas_.used[at], t,
                 ephemeris_validity_s(GnssSystem::kSbas),
                 [](const SbasEphemeris&) { return true; });
}

std::optional<int> EphemerisStore::glonass_channel(SatId sat) const noexcept {
  const int index = sat_index(sat);
  if (index < 0 || sat.system != GnssSystem::kGlonass)
    return std::nullopt;
  const std::size_t at = static_cast<std::size_t>(index);
  const GlonassEphemeris* first = glonass_.items.data() + at * per_satellite_;
  const GlonassEphemeris* latest = nullptr;
  for (std::size_t i = 0; i < glonass_.used[at]; ++i) {
    if (latest == nullptr || first[i].toe > latest->toe)
      latest = &first[i];
  }
  if (latest == nullptr)
    return std::nullopt;
  return latest->frequency_channel;
}

std::size_t EphemerisStore::size() const noexcept {
  std::size_t n = 0;
  for (int i = 0; i < kMaxSatellites; ++i) {
    n += kepler_.used[static_cast<std::size_t>(i)] + glonass_.used[static_cast<std::size_t>(i)] +
         sbas_.used[static_cast<std::size_t>(i)];
  }
  return n;
}

}  // namespace gici::gnss
