// Satellite states from precise products: SP3 orbits, RINEX clocks and the
// satellites' antenna phase centre offsets from ANTEX.
//
// Orbit: the core's PreciseOrbit (core/precise_products.hpp) interpolates the
// SP3 positions with a Lagrange polynomial through 11 samples (degree 10,
// Neville's scheme; PreciseProductOptions::interpolation_points), centred on
// t and never across a gap (neighbouring samples more than 2 x the nominal
// step apart) nor beyond the first or last sample: no extrapolation. The
// velocity is the derivative of that polynomial (or the product's own).
// Clock: linear between the two RINEX clock samples around t (PreciseClock),
// or, for a satellite the clock file does not hold (or without a clock
// file), linear between the SP3 clock samples; a gap of more than 1.5 x the
// step is an error. The periodic relativistic correction -2 r.v / c^2 (IS-GPS-200
// 20.3.3.3.3.1), which the products leave out, is added.
//
// The SP3 positions are the satellite's centre of mass (IGS convention);
// broadcast orbits are its antenna phase centre. The offset from ANTEX is
// given in the satellite body frame and applied with the nominal yaw
// attitude: e_z from the satellite to the Earth's centre, e_y = e_z x e_sun
// (unit), e_x = e_y x e_z, e_sun the unit vector from the satellite to the
// Sun. For an ionosphere-free pair the offset is the same combination of the
// two frequencies' offsets as the observations; a frequency the ANTEX entry
// lacks takes the first frequency's offset. Yaw manoeuvres (eclipse, noon
// turns) are not modelled.
//
// Sun: the low-precision formula of the Astronomical Almanac (section C,
// "Sun": mean longitude, mean anomaly, ecliptic longitude with the 1.915 and
// 0.020 degree equation of centre, obliquity 23.439 - 4e-7 deg/day; about
// 0.01 deg 1950-2050), rotated to ECEF by the Greenwich mean sidereal time
// (GMST = 18.697374558 h + 24.06570982441908 h/day since J2000, UT1 ~ UTC);
// nutation and polar motion are ignored (a few arc seconds).
//
// Everything here allocates nothing once the products are loaded.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>

#include "gici/core/antenna_model.hpp"
#include "gici/core/precise_products.hpp"
#include "gici/core/result.hpp"
#include "gici/core/time.hpp"
#include "gici/estimator/gnss/ephemeris_store.hpp"
#include "gici/estimator/gnss/satellite_states.hpp"

namespace gici::gnss {

inline constexpr double kAstronomicalUnit_m = 149597870700.0;

// Sun position (ECEF, m) at t.
Eigen::Vector3d sun_position_ecef_m(GpsTime t) noexcept;

// Nominal yaw attitude of a satellite at sat_ecef_m with the Sun at
// sun_ecef_m: the columns are e_x, e_y, e_z (ECEF). kInvalidArgument when the
// Sun, the satellite and the Earth's centre are (numerically) aligned.
Result<Eigen::Matrix3d> nominal_yaw_attitude(const Eigen::Vector3d& sat_ecef_m,
                                             const Eigen::Vector3d& sun_ecef_m) noexcept;

enum class MissingAntenna : std::uint8_t {
  kReject,    // a satellite without an ANTEX entry has no state (kNotFound)
  kNoOffset,  // it keeps its centre-of-mass position
};

// Offset antenna phase centre - centre of mass (ECEF, m) at t of the
// satellite at com_ecef_m from its entry in `antennas` (may be null), for
// band1 alone (band2 == 0) or the ionosphere-free pair, in the nominal yaw
// attitude (above); a satellite without an entry follows `missing`.
Result<Eigen::Vector3d> satellite_antenna_offset_ecef_m(const AntennaSet* antennas,
                                                        MissingAntenna missing, SatId sat,
                                                        GpsTime t,
                                                        const Eigen::Vector3d& com_ecef_m,
                                                        int band1, int band2) noexcept;

struct PreciseStatesOptions {
  MissingAntenna missing_antenna = MissingAntenna::kReject;
  // Orbit and clock variance reported with each state (m^2): 0.1 m, far
  // below the code noise.
  double variance_m2 = 0.01;
};

class PreciseStates final : public CentreOfMassSource {
 public:
  // orbit: finalized. clocks, antennas: optional (nullptr: SP3 clocks; no
  // offset, i.e. every satellite is treated by options.missing_antenna).
  // broadcast: optional; gives the group delays of the signals (TGD, BGD:
  // the products' clocks refer to the same ionosphere-free code pair as the
  // broadcast clocks of GPS and Galileo) and GLONASS channels.
  PreciseStates(const PreciseOrbit& orbit, const PreciseClock* clocks, const AntennaSet* antennas,
                const EphemerisStore* broadcast, PreciseStatesOptions options = {}) noexcept;

  // Centre of mass position and velocity, and the clock (with the
  // relativistic correction) at t.
  [[nodiscard]] Result<SatState> centre_of_mass_state(SatId sat, GpsTime t) const noexcept override;
  // Offset antenna phase centre - centre of mass (ECEF, m) at t for the
  // satellite at com_ecef_m, for band1 alone (band2 == 0) or the
  // ionosphere-free pair.
  [[nodiscard]] Result<Eigen::Vector3d> antenna_offset_ecef_m(SatId sat, GpsTime t,
                                                              const Eigen::Vector3d& com_ecef_m,
                                                              int band1,
                                                              int band2) const noexcept override;
  // Antenna phase centre state: centre_of_mass_state() + antenna_offset_ecef_m().
  [[nodiscard]] Result<SatState> antenna_state(SatId sat, GpsTime t, int band1,
                                               int band2) const noexcept;

  Status states(const StateRequest& request, StateResult& out) const noexcept override;
  [[nodiscard]] std::optional<int> glonass_channel(SatId sat) const noexcept override;

  [[nodiscard]] const PreciseStatesOptions& options() const noexcept { return options_; }

 private:
  const PreciseOrbit* orbit_;
  const PreciseClock* clocks_;
  const AntennaSet* antennas_;
  const EphemerisStore* broadcast_;
  PreciseStatesOptions options_;
};

}  // namespace gici::gnss
