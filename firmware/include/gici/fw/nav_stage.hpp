// The navigation end of the estimator thread: GPS time from the PPS clock
// model, and loosely coupled GNSS/INS on the receiver stream's SPP solutions.
//
//   PPS edges (PPS thread ring) ---on_pps_edge----+
//   TIME logs (OEM4 decoder) -----on_receiver_time+--> timing::PpsClock
//   SPP solutions (SppStage) -----on_spp_solution---> GPS time -> board time
//                                                      (the clock model) -> LcEstimator::add_gnss
//   IMU samples (IMU ring) -------on_imu------------> LcEstimator::add_imu
//                                                      -> LcSnapshot -> LatestValue (export)
//
// The estimator works on the board clock (the IMU's stamps); a GNSS epoch,
// stamped in GPS time by the receiver, is moved to board time with the clock
// model's current mapping, and only when that mapping is good
// (max_time_sigma_ns, a fine state: kLocked or kHoldover); otherwise the
// epoch is counted as without time and left out. The clock snapshot is
// published for the export (board -> GPS time of each record).
//
// Solutions: for every GNSS epoch given to the estimator, once the IMU has
// passed its time, the antenna position, IMU attitude and status at that
// time are kept (a history reserved at construction). An epoch the SPP
// could not solve (an outage: too few satellites) but the clock model maps
// gets the IMU propagation at its time as well (gnss_used false), so the
// output goes on through an outage, flagged kDeadReckoning once it lasts
// longer than LcConfig::gnss_timeout_s.
//
// Late epochs. An epoch's lateness is the board time its RANGE log arrived
// less its own board time (nominally the receiver's latency and the line
// time, 0.1-0.3 s). An epoch more than max_gnss_lateness_s late is dropped
// before the estimator, counted (gnss_late_dropped) and logged with its
// time and lateness. Within the limit it goes to the estimator even when a
// newer epoch came first: the estimator places it in its window (joins the
// state of its time or inserts one, loose_coupling.hpp) and its solution is
// the window's estimate at that state, kept when it arrives (NavEpoch::late;
// the history is then not in time order). The limit is held to what the
// window surely spans without GNSS (its states max_imu_interval_s apart, the
// newest up to max_gnss_delay_s behind the IMU, one state given up to make
// room): (window_size - 2) * max_imu_interval_s + max_gnss_delay_s.
//
// Consistency. The estimator gates each fix against its INS prediction and
// the stage turns its jump handling on (LcConfig::jump_handling, the gate
// jump_gate_sigmas = 5 of the fix's sigmas, jump_reset_epochs = 5;
// loose_coupling.hpp): a fix beyond the gate is held out while the INS
// coasts; a run of them that ends with a consistent fix is rejected as
// outliers; five in a row that agree re-anchor the estimator's window onto
// the moved antenna (docs/architecture.md, position_jump). The report shows
// the estimator's counts (LcCounters: fixes_gated, fixes_beyond_gate,
// jump_held, jump_rejected, jump_reanchors).
//
// Everything is sized at create(); the handlers allocate nothing of ours
// (Ceres allocates inside a solve, as loose_coupling.hpp says).
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "gici/core/imu.hpp"
#include "gici/core/latest_value.hpp"
#include "gici/core/logging.hpp"
#include "gici/core/result.hpp"
#include "gici/drivers/tersus/oem4_decoder.hpp"
#include "gici/estimator/gnss/spp.hpp"
#include "gici/estimator/ins/loose_coupling.hpp"
#include "gici/estimator/timing/pps_clock.hpp"
#include "gici/fw/export_stage.hpp"
#include "gici/fw/gnss_stream_stage.hpp"
#include "gici/fw/spp_stage.hpp"
#include "gici/fw/status_line.hpp"
#include "gici/hal/pps.hpp"

namespace gici::fw {

// The estimator's configuration as the stage uses it: jump handling on.
inline ins::LcConfig nav_stage_lc_config() noexcept {
  ins::LcConfig c;
  c.jump_handling = true;
  c.jump_gate_sigmas = 5.0;
  c.jump_reset_epochs = 5;
  return c;
}

struct NavStageConfig {
  ins::LcConfig lc = nav_stage_lc_config();
  timing::PpsClockConfig clock;
  // A GNSS epoch is given to the estimator only when the clock model maps
  // its GPS time with a fine state and a sigma at most this (ns).
  double max_time_sigma_ns = 1000.0;
  // The SPP's formal position covariance goes to the estimator as it is
  // (LcConfig::position_sigma_floor_m applies); the solver gives no velocity
  // covariance, so the velocity gets this standard deviation (0: the
  // estimator's velocity_sigma_floor_m_s) — as gici-pos --mode lc on an SPP
  // .pos file, whose velocity sigmas are blank.
  double spp_velocity_sigma_m_s = 0.0;
  // Latest a GNSS epoch may arrive and still be used (s; see above).
  double max_gnss_lateness_s = 2.0;
  std::size_t history = 100'000;  // epoch solutions kept
};

// One GNSS epoch's fused solution.
struct NavEpoch {
  GpsTime time;                // the GNSS epoch
  std::int64_t board_ns = 0;   // its board time (the clock model's mapping)
  double time_sigma_ns = 0.0;  // of that mapping
  timing::ClockQuality time_quality = timing::ClockQuality::kUnsynchronised;  // of that mapping
  ins::LcStatus status = ins::LcStatus::kAligning;
  Eigen::Vector3d antenna_position_ecef_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d velocity_ecef_m_s = Eigen::Vector3d::Zero();  // IMU
  Eigen::Vector4d q_eb = Eigen::Vector4d(0, 0, 0, 1);           // x y z w, body -> ECEF
  bool gnss_used = true;  // false: the SPP failed at this epoch (the IMU propagation)
  bool late = false;      // came after a newer epoch's solution: the window's estimate at its state
};

struct NavStageCounts {
  std::uint64_t pps_edges = 0;
  std::uint64_t time_messages = 0;
  std::uint64_t gnss_epochs = 0;          // SPP solutions offered
  std::uint64_t gnss_not_solved = 0;      // the SPP failed: nothing to give
  std::uint64_t gnss_coasted = 0;         // of those, timed: the IMU propagation is kept
  std::uint64_t gnss_without_time = 0;    // the clock model could not map it finely enough
  std::uint64_t gnss_fed = 0;             // given to the estimator
  std::uint64_t gnss_refused = 0;         // the estimator refused (an error status)
  std::uint64_t gnss_late_dropped = 0;    // more than max_gnss_lateness_s late: not fed
  std::uint64_t gnss_out_of_order = 0;    // fed after a newer epoch
  std::int64_t gnss_lateness_ns_max = 0;  // largest lateness of an epoch fed
  std::uint64_t epochs_late = 0;          // epoch solutions taken from the window (late)
  // Fed or coasted epochs with no solution to keep: before the estimator has
  // states (the heading), or behind its newest state with no state of theirs.
  std::uint64_t epochs_unsolved = 0;
  std::uint64_t imu_samples = 0;
  std::uint64_t imu_refused = 0;  // the estimator refused (order, gap, non-finite)
  std::uint64_t snapshots_published = 0;
  std::uint64_t epochs_solved = 0;           // epoch solutions produced
  std::uint64_t history_full = 0;            // not kept (history capacity reached)
  std::uint64_t pending_full = 0;            // fed epochs whose solution was not tracked
  std::array<std::uint64_t, 5> by_status{};  // of the epoch solutions, by LcStatus
  std::int64_t add_gnss_ns_max = 0;          // wall time of the slowest add_gnss (the solve)
  std::int64_t add_gnss_ns_total = 0;
  LatencyHistogram add_gnss_time;  // wall time of each add_gnss (the solve), fixed bins
};

class NavStage {
 public:
  static Result<std::unique_ptr<NavStage>> create(const NavStageConfig& config);
  ~NavStage();
  NavStage(const NavStage&) = delete;
  NavStage& operator=(const NavStage&) = delete;

  void on_pps_edge(const hal::PpsEdge& edge) noexcept;
  // A receiver TIME log (or another fine-timed log) that arrived at board
  // time `arrival_ns`; `time_status` is the OEM4 header's.
  void on_receiver_time(std::int64_t arrival_ns, GpsTime gps, std::uint8_t time_status,
                        double receiver_clock_offset_s, bool offset_valid) noexcept;
  // `arrival_ns`: board time the epoch's RANGE log arrived (its lateness).
  void on_spp_solution(const gnss::SppSolution& solution, std::int64_t arrival_ns) noexcept;
  void on_imu(const ImuSample& sample) noexcept;
  // Board time has reached now_ns (closes PPS pairing windows).
  void advance(std::int64_t now_ns) noexcept;

  // The export reads these (any thread).
  [[nodiscard]] const LatestValue<ins::LcSnapshot>& handover() const noexcept { return handover_; }
  [[nodiscard]] const LatestValue<timing::PpsClockSnapshot>& clock_handover() const noexcept {
    return clock_handover_;
  }

  // The estimator thread (or after it ended).
  [[nodiscard]] const NavStageCounts& counts() const noexcept { return counts_; }
  [[nodiscard]] const std::vector<NavEpoch>& history() const noexcept { return history_; }
  [[nodiscard]] const timing::PpsClock& clock() const noexcept { return clock_; }
  [[nodiscard]] const ins::LcEstimator& estimator() const noexcept { return *lc_; }

 private:
  explicit NavStage(const NavStageConfig& config);
  void publish_clock() noexcept;
  void record_due(std::int64_t imu_t_ns) noexcept;
  bool too_late(GpsTime time, std::int64_t board_ns, std::int64_t arrival_ns) noexcept;

  struct Pending {
    GpsTime time;
    std::int64_t board_ns = 0;
    double sigma_ns = 0.0;
    timing::ClockQuality quality = timing::ClockQuality::kUnsynchronised;
    bool gnss_used = true;
  };
  void queue_pending(const Pending& p) noexcept;
  static constexpr std::size_t kPendingSlots = 64;

  NavStageConfig config_;
  timing::PpsClock clock_;
  std::unique_ptr<ins::LcEstimator> lc_;
  LatestValue<ins::LcSnapshot> handover_;
  LatestValue<timing::PpsClockSnapshot> clock_handover_;
  std::array<Pending, kPendingSlots> pending_{};
  std::size_t pending_head_ = 0;
  std::size_t pending_count_ = 0;
  std::int64_t last_imu_ns_ = 0;
  bool have_imu_ = false;
  std::int64_t newest_fed_ns_ = 0;  // board time of the newest epoch fed (or coasted)
  log::RateLimitedLog late_log_{1'000'000'000};
  std::vector<NavEpoch> history_;
  NavStageCounts counts_;
};

// The OEM4 decoder's handler in the estimator thread: observations, ephemerides
// and IONUTC go to the SPP stage; each epoch's SPP solution and every TIME log
// (arrival = the time tag of the chunk it completed in) go on to the
// navigation stage when there is one.
class NavLogRouter final : public drivers::tersus::Oem4LogHandler {
 public:
  NavLogRouter(SppStage& spp, NavStage* nav, const GnssStreamStage& stream) noexcept
      : spp_(spp), nav_(nav), stream_(stream) {}

  void on_observations(const ObsEpoch& epoch, const drivers::tersus::Oem4Frame& frame) override;
  void on_kepler_ephemeris(const KeplerEphemeris& eph,
                           const drivers::tersus::Oem4Frame& frame) override {
    spp_.on_kepler_ephemeris(eph, frame);
  }
  void on_glonass_ephemeris(const GlonassEphemeris& eph,
                            const drivers::tersus::Oem4Frame& frame) override {
    spp_.on_glonass_ephemeris(eph, frame);
  }
  void on_iono_utc(const IonoUtcParams& params, const drivers::tersus::Oem4Frame& frame) override {
    spp_.on_iono_utc(params, frame);
  }
  void on_time(const drivers::tersus::Oem4Time& time,
               const drivers::tersus::Oem4Frame& frame) override;
  void on_position(const drivers::tersus::Oem4Position& position,
                   const drivers::tersus::Oem4Frame& frame) override;

  [[nodiscard]] std::uint64_t time_logs() const noexcept { return time_logs_; }
  // Before the run: each epoch's SPP solution goes on to the status line.
  void set_status(StatusLine* status) noexcept { status_ = status; }

 private:
  SppStage& spp_;
  NavStage* nav_;
  const GnssStreamStage& stream_;
  StatusLine* status_ = nullptr;
  std::uint64_t time_logs_ = 0;
};

}  // namespace gici::fw
