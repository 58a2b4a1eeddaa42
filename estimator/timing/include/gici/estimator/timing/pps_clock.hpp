// The PPS clock model: maps board time (hal::Clock, int64 ns) to GPS time and back.
//
// Inputs
//   - PPS edges: the board time of each assert edge and the source's sequence
//     counter (hal::PpsEdge). The receiver steers its PPS to the GPS second
//     (NovAtel: within 50 ns in FINESTEERING).
//   - Receiver time messages: the GPS time a message names (OEM4 header week +
//     milliseconds, e.g. of the TIME log sent ONTIME 1, which gives the GPS time
//     of the receiver's 1PPS), its grade (from the header's GPS reference time
//     status) and the board time it arrived. NovAtel: GPS time = receiver time -
//     offset, with the TIME log's receiver clock offset.
//   Either may be missing, late, duplicated or delivered out of order.
//
// Pairing rule. An edge at board time e is decided once the model has seen a
// board time at or past e + max_latency (from any input or advance()). Its
// candidates are the fine messages whose arrival a satisfies
// min_latency < a - e <= max_latency and whose GPS time is on a whole second
// (within second_tolerance). The edge is then
//   - paired with second S when every candidate names S (extra copies are
//     counted as duplicates) and no candidate also falls into the window of
//     another edge;
//   - refused as ambiguous (counted) when the candidates name different
//     seconds, or a candidate lies in the windows of two edges;
//   - refused as spurious (counted) when the model predicts well enough
//     (sigma below infer_max_sigma) that the edge is off the whole-second grid
//     (beyond gate_sigma) while a candidate also lies in the window of an edge
//     on the grid (a glitch); edges off the grid do not make a message
//     ambiguous;
//   - without a candidate: given the second nearest to the model's prediction
//     when the prediction is good to infer_max_sigma (counted as inferred;
//     such an edge never counts as evidence of a step), else counted unpaired.
// The GPS time of a paired edge is S - receiver clock offset.
//
// Filter. Two states relative to an anchor pair (board ns, GPS ns), re-anchored
// at every accepted edge: x0 = board - GPS offset residual (ns) and
// x1 = frequency error (ns per s; 1 ppm = 1000 ns/s). The time axis is GPS
// time, so a gap of k seconds (missed edges, lost messages) is a prediction
// over k s, never a frequency change. Process noise is the two-state clock
// model with white frequency noise q1 (ns^2/s) and random-walk frequency noise
// q2 ((ns/s)^2/s):
//   Q(tau) = [[q1 tau + q2 tau^3 / 3, q2 tau^2 / 2], [q2 tau^2 / 2, q2 tau]].
// Measurement: the edge's board time, noise pps_sigma. An innovation beyond
// gate_sigma sigmas is refused; step_edges consecutive refused paired edges
// whose residuals agree with each other are a step (board clock stepped or GPS
// time jumped): the offset is re-initialised at the newest of them, the
// frequency estimate is kept, the step is counted and logged.
//
// Quality (of the model at a given board time):
//   kUnsynchronised  no pairing and no receiver time yet
//   kCoarse          receiver time only: message GPS time + (b - arrival +
//                    coarse_latency), 1-sigma coarse_sigma plus the drift bound
//   kConverging      paired, fewer than lock_edges accepted or sigma above lock_sigma
//   kLocked          converged and an edge accepted within holdover_after
//   kHoldover        converged but no edge accepted for holdover_after: the drift
//                    is extrapolated, the sigma grows with Q(tau)
//   kStepDetected    re-initialised after a step, not yet converged again
// When the extrapolated sigma exceeds the coarse sigma, the coarse mapping is
// used instead.
//
// Pure math: no device or thread code; nothing allocates after construction.
// Not thread-safe: one owner feeds it; other threads read a snapshot()
// (a trivially copyable value) published through a double buffer.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string_view>

#include "gici/core/time.hpp"

namespace gici::timing {

enum class ClockQuality : std::uint8_t {
  kUnsynchronised,
  kCoarse,
  kConverging,
  kLocked,
  kHoldover,
  kStepDetected,
};
[[nodiscard]] std::string_view to_string(ClockQuality quality) noexcept;

// NovAtel GPS reference time status (byte 13 of the OEM4 header; OEM7 manual,
// "GPS Reference Time Status").
namespace novatel_time_status {
inline constexpr std::uint8_t kUnknown = 20;
inline constexpr std::uint8_t kApproximate = 60;
inline constexpr std::uint8_t kCoarseAdjusting = 80;
inline constexpr std::uint8_t kCoarse = 100;
inline constexpr std::uint8_t kCoarseSteering = 120;
inline constexpr std::uint8_t kFreewheeling = 130;
inline constexpr std::uint8_t kFineAdjusting = 140;
inline constexpr std::uint8_t kFine = 160;
inline constexpr std::uint8_t kFineBackupSteering = 170;
inline constexpr std::uint8_t kFineSteering = 180;
inline constexpr std::uint8_t kSatTime = 200;
}  // namespace novatel_time_status

// What a receiver time message is good for.
enum class ReceiverTimeGrade : std::uint8_t {
  kUnusable,  // time unknown/approximate, or a satellite-data time (SATTIME)
  kCoarse,    // ~10 ms (COARSE*, FREEWHEELING, FINEADJUSTING): coarse mapping only
  kFine,      // FINE, FINEBACKUPSTEERING, FINESTEERING: may be paired with an edge
};
// FINE* -> kFine; COARSEADJUSTING..FINEADJUSTING -> kCoarse; others kUnusable.
[[nodiscard]] ReceiverTimeGrade grade_of_novatel_time_status(std::uint8_t status) noexcept;

struct ReceiverTime {
  std::int64_t arrival_ns = 0;  // board time the message arrived (UART time tag)
  GpsTime gps;                  // GPS time the message names (header week + ms)
  ReceiverTimeGrade grade = ReceiverTimeGrade::kUnusable;
  // TIME log receiver clock offset (receiver minus GPS time); 0 without a TIME log.
  std::int64_t receiver_clock_offset_ns = 0;
};

struct PpsClockConfig {
  // Pairing window: min_latency < arrival - edge <= max_latency.
  std::int64_t min_latency_ns = 0;
  std::int64_t max_latency_ns = 900 * kNsPerMs;
  // How far from a whole second a fine message's time may be to name a second.
  std::int64_t second_tolerance_ns = kNsPerMs / 2;
  // An edge without a message gets the predicted second when the prediction's
  // sigma is below this.
  double infer_max_sigma_ns = 1e6;

  // Oscillator of the board (TCXO/crystal): frequency error up to +-50 ppm is
  // the initial 1-sigma of x1; white FM q1 = 1 ns^2/s (sigma_y(1 s) = 1e-9);
  // random-walk FM q2 = 3 (ns/s)^2/s (sigma_y(100 s) = 1e-8, a crystal under
  // slow temperature change). Over a 600 s holdover this gives a sigma of about
  // 15 us.
  double max_drift_ppm = 50.0;
  double white_fm_ns2_per_s = 1.0;
  double random_walk_fm_ns2_per_s3 = 3.0;
  // Edge time-stamping noise (receiver PPS jitter + interrupt latency).
  double pps_sigma_ns = 100.0;

  double gate_sigma = 5.0;  // innovation gate (sigmas)
  int step_edges = 3;       // consecutive refused paired edges that make a step
  int lock_edges = 10;      // accepted edges before kLocked
  double lock_sigma_ns = 500.0;
  std::int64_t holdover_after_ns = 3 * kNsPerSecond;  // one missed edge is not yet holdover

  // Coarse mapping from receiver time alone.
  std::int64_t coarse_latency_ns = 110 * kNsPerMs;
  double coarse_sigma_ns = 60e6;
};

struct PpsClockCounters {
  std::uint64_t edges = 0;            // on_edge() calls
  std::uint64_t duplicate_edges = 0;  // same sequence or board time as a known edge
  std::uint64_t late_edges = 0;       // older than an edge already decided
  std::uint64_t sequence_gaps = 0;    // edges the source's sequence shows as missed
  std::uint64_t messages = 0;         // on_receiver_time() calls
  std::uint64_t unusable_messages = 0;
  std::uint64_t coarse_messages = 0;      // used for the coarse mapping only
  std::uint64_t off_second_messages = 0;  // fine, but not on a whole second
  std::uint64_t duplicate_messages = 0;   // a second already named
  std::uint64_t late_messages = 0;        // arrived for an edge already decided
  std::uint64_t message_overflow = 0;     // pending messages dropped (buffer full)
  std::uint64_t unmatched_messages = 0;   // fine, on a second, but in no edge's window
  std::uint64_t paired_edges = 0;
  std::uint64_t inferred_edges = 0;
  std::uint64_t unpaired_edges = 0;
  std::uint64_t ambiguous_pairs = 0;
  std::uint64_t stale_pairs = 0;         // second not after the last accepted one
  std::uint64_t wrong_second_pairs = 0;  // residual a whole number of seconds
  std::uint64_t outlier_edges = 0;       // paired, refused by the gate (other residual)
  std::uint64_t spurious_edges = 0;      // inferred edge off the second grid
  std::uint64_t accepted_edges = 0;
  std::uint64_t missed_seconds = 0;  // seconds skipped between accepted edges
  std::uint64_t initialisations = 0;
  std::uint64_t steps_detected = 0;
};

// A step of the board clock against GPS time.
struct StepEvent {
  std::int64_t board_ns = 0;  // edge that confirmed the step
  double step_ns = 0.0;       // board - GPS offset change
};

// Board time -> GPS time (or back) with its 1-sigma and the quality.
struct GpsConversion {
  GpsTime gps;
  double sigma_ns = 0.0;
  ClockQuality quality = ClockQuality::kUnsynchronised;
};
struct BoardConversion {
  std::int64_t board_ns = 0;
  double sigma_ns = 0.0;
  ClockQuality quality = ClockQuality::kUnsynchronised;
};

// The model's solution at one moment: a value other threads can hold and
// evaluate (trivially copyable, no pointers).
struct PpsClockSnapshot {
  // Fine state (valid when has_fine).
  bool has_fine = false;
  bool converged = false;  // locked at least once since the last (re)initialisation
  bool after_step = false;
  std::int64_t anchor_board_ns = 0;
  std::int64_t anchor_gps_ns = 0;
  double offset_ns = 0.0;              // x0
  double drift_ns_per_s = 0.0;         // x1
  std::array<double, 3> covariance{};  // P00, P01, P11
  std::int64_t last_accepted_board_ns = 0;
  // Coarse state (valid when has_coarse).
  bool has_coarse = false;
  std::int64_t coarse_board_ns = 0;  // arrival - coarse_latency
  std::int64_t coarse_gps_ns = 0;
  // Model constants needed to extrapolate.
  double q1 = 0.0;
  double q2 = 0.0;
  double coarse_sigma_ns = 0.0;
  double max_drift_ppm = 0.0;
  std::int64_t holdover_after_ns = 0;

  [[nodiscard]] GpsConversion to_gps(std::int64_t board_ns) const noexcept;
  [[nodiscard]] BoardConversion to_board(GpsTime gps) const noexcept;
  // 1-sigma of the fine mapping tau seconds after the anchor.
  [[nodiscard]] double fine_sigma_ns(double tau_s) const noexcept;
};

class PpsClock {
 public:
  explicit PpsClock(const PpsClockConfig& config = {}) noexcept;

  void on_edge(std::int64_t board_ns, std::uint64_t sequence) noexcept;
  void on_receiver_time(const ReceiverTime& message) noexcept;
  // Tells the model board time has reached now_ns (decides edges whose window closed).
  void advance(std::int64_t now_ns) noexcept;

  [[nodiscard]] GpsConversion to_gps(std::int64_t board_ns) const noexcept {
    return snapshot_.to_gps(board_ns);
  }
  [[nodiscard]] BoardConversion to_board(GpsTime gps) const noexcept {
    return snapshot_.to_board(gps);
  }
  // Quality at the newest board time seen.
  [[nodiscard]] ClockQuality quality() const noexcept { return to_gps(now_ns_).quality; }
  [[nodiscard]] const PpsClockSnapshot& snapshot() const noexcept { return snapshot_; }
  [[nodiscard]] const PpsClockCounters& counters() const noexcept { return counters_; }
  [[nodiscard]] const PpsClockConfig& config() const noexcept { return config_; }
  // The newest step (board_ns 0: none yet).
  [[nodiscard]] const StepEvent& last_step() const noexcept { return last_step_; }
  // Board time of the edge that first reached kLocked since the last (re)start (0: not yet).
  [[nodiscard]] std::int64_t locked_since_ns() const noexcept { return locked_since_ns_; }

  static constexpr std::size_t kEdgeSlots = 8;
  static constexpr std::size_t kMessageSlots = 16;

 private:
  struct EdgeSlot {
    std::int64_t board_ns = 0;
    std::uint64_t sequence = 0;
    bool used = false;
    bool decided = false;
    bool on_grid = true;  // near a predicted whole second (or no prediction good enough)
  };
  struct MessageSlot {
    std::int64_t arrival_ns = 0;
    std::int64_t second_ns = 0;  // the whole GPS second named
    std::int64_t receiver_clock_offset_ns = 0;
    bool used = false;
    bool matched = false;  // was a candidate of some edge
  };

  void decide_ready() noexcept;
  void decide(const EdgeSlot& edge) noexcept;
  [[nodiscard]] bool on_grid(std::int64_t edge_ns) const noexcept;
  [[nodiscard]] int edges_in_window(std::int64_t arrival_ns) const noexcept;
  [[nodiscard]] bool in_window(std::int64_t edge_ns, std::int64_t arrival_ns) const noexcept;
  void measure(std::int64_t board_ns, std::int64_t gps_ns, bool inferred) noexcept;
  void initialise(std::int64_t board_ns, std::int64_t gps_ns, double drift,
                  double drift_var) noexcept;
  void refuse(std::int64_t board_ns, std::int64_t gps_ns, double residual_ns, double sigma_ns,
              bool inferred, bool stale) noexcept;
  void drop_old_messages() noexcept;

  PpsClockConfig config_;
  PpsClockSnapshot snapshot_;
  PpsClockCounters counters_;
  StepEvent last_step_;
  std::array<EdgeSlot, kEdgeSlots> edges_{};
  std::array<MessageSlot, kMessageSlots> messages_{};
  std::int64_t now_ns_ = std::numeric_limits<std::int64_t>::min();
  std::int64_t last_decided_edge_ns_ = std::numeric_limits<std::int64_t>::min();
  std::uint64_t last_sequence_ = 0;
  std::int64_t last_offset_ns_ = 0;  // receiver clock offset of the newest pair
  std::int64_t coarse_arrival_ns_ = std::numeric_limits<std::int64_t>::min();
  int accepted_since_init_ = 0;
  std::int64_t locked_since_ns_ = 0;
  // Run of consecutive refused paired edges (step evidence).
  int outlier_run_ = 0;
  double outlier_run_residual_ns_ = 0.0;
};

}  // namespace gici::timing
