// Precise products of a simulated scenario: the orbits and clocks the
// simulator used, in the files PPP reads (SP3-c and RINEX clock 3.00).
//
// The simulated signals leave the point the broadcast ephemeris gives
// (satellite_state(), estimator/gnss): the simulator has no antenna phase
// centre offset, so that point is both the centre of mass and the phase
// centre. The SP3 holds it (a run uses it with --missing-sat-antenna com and
// no satellite ANTEX); the clock file holds the broadcast clock without its
// relativistic term, i.e. clock_s + 2 r.v / c^2 of the same orbit, which
// PreciseStates adds back (precise_orbit.hpp). Each epoch takes the
// ephemeris the simulator selects at that time, with times outside the run
// clamped to its first and last epoch (a run shorter than a GPS ephemeris'
// validity has one ephemeris per GPS satellite, so the products are smooth;
// Galileo's 10-minute ephemerides can switch inside a run and make steps the
// interpolation does not follow).
//
//   sim.sp3   positions every sp3_interval_s (5 min) from 30 min before the
//             run to 30 min after it (the 11-point interpolation's reach)
//   sim.clk   satellite clocks (AS) every clock_interval_s (30 s) over the
//             same span
#pragma once

#include <string>
#include <vector>

#include "gici/core/ids.hpp"
#include "gici/core/result.hpp"
#include "gici/core/time.hpp"
#include "gici/estimator/gnss/ephemeris_store.hpp"

namespace gici::scenario {

struct ProductsConfig {
  double sp3_interval_s = 300.0;
  double clock_interval_s = 30.0;
  double margin_s = 1800.0;  // before the start and after the end
};

// Writes sp3_path and clock_path for the GPS and Galileo satellites of
// `sats` (those PPP uses) over [start, end].
Status write_precise_products(const gnss::EphemerisStore& store, const std::vector<SatId>& sats,
                              GpsTime start, GpsTime end, const std::string& sp3_path,
                              const std::string& clock_path, const ProductsConfig& config = {});

}  // namespace gici::scenario
