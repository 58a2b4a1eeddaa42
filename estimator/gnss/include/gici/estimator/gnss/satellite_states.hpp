// Where the SPP solver takes its satellite states from: an interface with one
// implementation per source (broadcast ephemerides here; precise products in
// precise_orbit.hpp).
//
// A request gives the reception time and the raw pseudorange at one or two
// receivers (rover, and the base in differential mode); the source returns
// the satellite's antenna phase centre position, velocity and clock at each
// transmission time t_tx = t_rx - P / c - dt_s, all from the same ephemeris
// (or product), so that their errors cancel in differences, plus the group
// delays of the two signals used, relative to the clock's reference.
//
// Errors: kNotFound when the source has nothing for the satellite at that
// time (no ephemeris, or outside / in a gap of the product), anything else
// when the computation failed.
#pragma once

#include <cstdint>
#include <optional>
#include <span>

#include "gici/core/ids.hpp"
#include "gici/core/result.hpp"
#include "gici/core/time.hpp"
#include "gici/estimator/gnss/broadcast_orbit.hpp"
#include "gici/estimator/gnss/ephemeris_store.hpp"

namespace gici::gnss {

struct Reception {
  GpsTime time;                // reception time (receiver clock, GPST)
  double pseudorange_m = 0.0;  // raw pseudorange of the first signal
};

struct StateRequest {
  SatId sat;
  std::span<const Reception> receptions;  // 1 or 2
  // Signal bands (RINEX band numbers) of the single-frequency signal and the
  // second one of an ionosphere-free pair (0: none).
  int band1 = 1;
  int band2 = 0;
  GalileoNav galileo = GalileoNav::kInav;  // which Galileo clock (I/NAV E1/E5b, F/NAV E1/E5a)
};

struct StateResult {
  std::span<SatState> states;  // one per reception, filled by the source
  double group_delay1_s = 0.0;
  double group_delay2_s = 0.0;
};

class SatelliteStateSource {
 public:
  virtual ~SatelliteStateSource() = default;
  // Fills out.states[0 .. request.receptions.size()). Allocates nothing.
  virtual Status states(const StateRequest& request, StateResult& out) const noexcept = 0;
  // GLONASS frequency channel when the observations do not carry it.
  [[nodiscard]] virtual std::optional<int> glonass_channel(SatId sat) const noexcept = 0;
};

// A source that also gives centre-of-mass states and the satellite antenna
// offsets separately (PPP applies the offset per frequency itself):
// PreciseStates (SP3 + clock + ANTEX, precise_orbit.hpp) and SsrStates
// (broadcast + SSR, ssr_states.hpp). Same error convention as states().
class CentreOfMassSource : public SatelliteStateSource {
 public:
  // Centre of mass position and velocity, and the clock, at t.
  [[nodiscard]] virtual Result<SatState> centre_of_mass_state(SatId sat,
                                                              GpsTime t) const noexcept = 0;
  // Antenna phase centre - centre of mass (ECEF, m) at t for band1 alone
  // (band2 == 0) or the ionosphere-free pair.
  [[nodiscard]] virtual Result<Eigen::Vector3d> antenna_offset_ecef_m(
      SatId sat, GpsTime t, const Eigen::Vector3d& com_ecef_m, int band1,
      int band2) const noexcept = 0;
};

// Group delay of a signal band relative to the broadcast clock's reference
// (s): GPS/QZSS TGD (x (f1/f)^2 on L2), Galileo BGD of the I/NAV or F/NAV
// pair, BeiDou TGD1 (B1I) / TGD2 (B2I); 0 otherwise.
double broadcast_group_delay_s(const KeplerEphemeris& eph, int band) noexcept;

// Broadcast ephemerides of an EphemerisStore: the one selected at the first
// reception's transmission time serves every reception.
class BroadcastStates final : public SatelliteStateSource {
 public:
  explicit BroadcastStates(const EphemerisStore& store) noexcept : store_(&store) {}
  Status states(const StateRequest& request, StateResult& out) const noexcept override;
  [[nodiscard]] std::optional<int> glonass_channel(SatId sat) const noexcept override {
    return store_->glonass_channel(sat);
  }
  [[nodiscard]] const EphemerisStore& store() const noexcept { return *store_; }

 private:
  const EphemerisStore* store_;
};

}  // namespace gici::gnss
