#include "gici/estimator/timing/pps_clock.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "gici/core/logging.hpp"

namespace gici::timing {
namespace {

constexpr double kNsPerSecondD = 1e9;
constexpr double kInfinity = std::numeric_limits<double>::infinity();

// a - b, saturating at the int64 limits.
std::int64_t diff_ns(std::int64_t a, std::int64_t b) noexcept {
  std::int64_t d = 0;
  if (__builtin_sub_overflow(a, b, &d))
    return a > b ? std::numeric_limits<std::int64_t>::max()
                 : std::numeric_limits<std::int64_t>::min();
  return d;
}

std::int64_t add_ns(std::int64_t a, std::int64_t b) noexcept {
  std::int64_t s = 0;
  if (__builtin_add_overflow(a, b, &s))
    return b > 0 ? std::numeric_limits<std::int64_t>::max()
                 : std::numeric_limits<std::int64_t>::min();
  return s;
}

std::int64_t round_to_ns(double ns) noexcept {
  if (!(std::abs(ns) < 9.2e18))
    return ns > 0 ? std::numeric_limits<std::int64_t>::max()
                  : std::numeric_limits<std::int64_t>::min();
  return std::llround(ns);
}

// The nearest whole GPS second (ns).
std::int64_t nearest_second_ns(std::int64_t gps_ns) noexcept {
  constexpr std::int64_t kMin = std::numeric_limits<std::int64_t>::min() / kNsPerSecond;
  constexpr std::int64_t kMax = std::numeric_limits<std::int64_t>::max() / kNsPerSecond;
  const std::int64_t whole = std::max(detail::floor_div(gps_ns, kNsPerSecond), kMin);
  const std::int64_t rest = gps_ns - whole * kNsPerSecond;
  return (rest >= kNsPerSecond / 2 && whole < kMax ? whole + 1 : whole) * kNsPerSecond;
}

// |d|, saturating (|INT64_MIN| does not exist).
std::int64_t abs_ns(std::int64_t d) noexcept {
  return d == std::numeric_limits<std::int64_t>::min() ? std::numeric_limits<std::int64_t>::max()
                                                       : (d < 0 ? -d : d);
}

}  // namespace

std::string_view to_string(ClockQuality quality) noexcept {
  switch (quality) {
    case ClockQuality::kUnsynchronised:
      return "unsynchronised";
    case ClockQuality::kCoarse:
      return "coarse";
    case ClockQuality::kConverging:
      return "converging";
    case ClockQuality::kLocked:
      return "locked";
    case ClockQuality::kHoldover:
      return "holdover";
    case ClockQuality::kStepDetected:
      return "step-detected";
  }
  return "invalid";
}

ReceiverTimeGrade grade_of_novatel_time_status(std::uint8_t status) noexcept {
  namespace s = novatel_time_status;
  switch (status) {
    case s::kFine:
    case s::kFineBackupSteering:
    case s::kFineSteering:
      return ReceiverTimeGrade::kFine;
    case s::kCoarseAdjusting:
    case s::kCoarse:
    case s::kCoarseSteering:
    case s::kFreewheeling:
    case s::kFineAdjusting:
      return ReceiverTimeGrade::kCoarse;
    default:
      return ReceiverTimeGrade::kUnusable;
  }
}

// ---------------------------------------------------------------------------
// PpsClockSnapshot
// ---------------------------------------------------------------------------
double PpsClockSnapshot::fine_sigma_ns(double tau_s) const noexcept {
  const double a = std::abs(tau_s);
  const double var = covariance[0] + 2.0 * tau_s * covariance[1] + tau_s * tau_s * covariance[2] +
                     q1 * a + q2 * a * a * a / 3.0;
  return std::sqrt(std::max(var, 0.0));
}

namespace {
ClockQuality fine_quality(const PpsClockSnapshot& s, std::int64_t board_ns) noexcept {
  if (!s.converged)
    return s.after_step ? ClockQuality::kStepDetected : ClockQuality::kConverging;
  if (diff_ns(board_ns, s.last_accepted_board_ns) > s.holdover_after_ns)
    return ClockQuality::kHoldover;
  return ClockQuality::kLocked;
}
double coarse_sigma(const PpsClockSnapshot& s, std::int64_t age_ns) noexcept {
  const double drift_ns = s.max_drift_ppm * 1e-6 * std::abs(static_cast<double>(age_ns));
  return std::hypot(s.coarse_sigma_ns, drift_ns);
}
}  // namespace

GpsConversion PpsClockSnapshot::to_gps(std::int64_t board_ns) const noexcept {
  GpsConversion out;
  out.sigma_ns = kInfinity;
  if (has_coarse) {
    const std::int64_t age_ns = diff_ns(board_ns, coarse_board_ns);
    out.gps = GpsTime::from_ns(add_ns(coarse_gps_ns, age_ns));
    out.sigma_ns = coarse_sigma(*this, age_ns);
    out.quality = ClockQuality::kCoarse;
  }
  if (has_fine) {
    const double d_ns = static_cast<double>(diff_ns(board_ns, anchor_board_ns));
    const double dg_ns = (d_ns - offset_ns) / (1.0 + drift_ns_per_s / kNsPerSecondD);
    const double sigma = fine_sigma_ns(dg_ns / kNsPerSecondD);
    if (sigma <= out.sigma_ns) {
      out.gps = GpsTime::from_ns(add_ns(anchor_gps_ns, round_to_ns(dg_ns)));
      out.sigma_ns = sigma;
      out.quality = fine_quality(*this, board_ns);
    }
  }
  return out;
}

BoardConversion PpsClockSnapshot::to_board(GpsTime gps) const noexcept {
  BoardConversion out;
  out.sigma_ns = kInfinity;
  if (has_coarse) {
    const std::int64_t age_ns = diff_ns(gps.ns(), coarse_gps_ns);
    out.board_ns = add_ns(coarse_board_ns, age_ns);
    out.sigma_ns = coarse_sigma(*this, age_ns);
    out.quality = ClockQuality::kCoarse;
  }
  if (has_fine) {
    const std::int64_t dg_ns = diff_ns(gps.ns(), anchor_gps_ns);
    const double tau_s = static_cast<double>(dg_ns) / kNsPerSecondD;
    const double sigma = fine_sigma_ns(tau_s);
    if (sigma <= out.sigma_ns) {
      const double correction_ns = offset_ns + drift_ns_per_s * tau_s;
      out.board_ns = add_ns(add_ns(anchor_board_ns, dg_ns), round_to_ns(correction_ns));
      out.sigma_ns = sigma;
      out.quality = fine_quality(*this, out.board_ns);
    }
  }
  return out;
}

// ---------------------------------------------------------------------------
// PpsClock
// ---------------------------------------------------------------------------
PpsClock::PpsClock(const PpsClockConfig& config) noexcept : config_(config) {
  snapshot_.q1 = config_.white_fm_ns2_per_s;
  snapshot_.q2 = config_.random_walk_fm_ns2_per_s3;
  snapshot_.coarse_sigma_ns = config_.coarse_sigma_ns;
  snapshot_.max_drift_ppm = config_.max_drift_ppm;
  snapshot_.holdover_after_ns = config_.holdover_after_ns;
}

bool PpsClock::in_window(std::int64_t edge_ns, std::int64_t arrival_ns) const noexcept {
  const std::int64_t latency_ns = diff_ns(arrival_ns, edge_ns);
  return latency_ns > config_.min_latency_ns && latency_ns <= config_.max_latency_ns;
}

bool PpsClock::on_grid(std::int64_t edge_ns) const noexcept {
  const PpsClockSnapshot& s = snapshot_;
  if (!s.has_fine)
    return true;
  const double d_ns = static_cast<double>(diff_ns(edge_ns, s.anchor_board_ns));
  const double dg_ns = (d_ns - s.offset_ns) / (1.0 + s.drift_ns_per_s / kNsPerSecondD);
  const double sigma_ns = s.fine_sigma_ns(dg_ns / kNsPerSecondD);
  if (!(sigma_ns < config_.infer_max_sigma_ns))
    return true;  // the prediction cannot tell
  // Distance of the edge's predicted receiver time from a whole second.
  const std::int64_t receiver_ns =
      add_ns(add_ns(s.anchor_gps_ns, round_to_ns(dg_ns)), last_offset_ns_);
  const double off_ns = static_cast<double>(diff_ns(receiver_ns, nearest_second_ns(receiver_ns)));
  const double r = config_.pps_sigma_ns * config_.pps_sigma_ns;
  return std::abs(off_ns) <= config_.gate_sigma * std::sqrt(sigma_ns * sigma_ns + r);
}

int PpsClock::edges_in_window(std::int64_t arrival_ns) const noexcept {
  int n = 0;
  for (const EdgeSlot& e : edges_)
    n += (e.used && e.on_grid && in_window(e.board_ns, arrival_ns)) ? 1 : 0;
  return n;
}

void PpsClock::on_edge(std::int64_t board_ns, std::uint64_t sequence) noexcept {
  ++counters_.edges;
  now_ns_ = std::max(now_ns_, board_ns);
  const bool duplicate = std::any_of(edges_.begin(), edges_.end(), [&](const EdgeSlot& e) {
    return e.used &&
           (e.board_ns == board_ns || (sequence != 0 && e.sequence == sequence &&
                                       abs_ns(diff_ns(e.board_ns, board_ns)) < kNsPerSecond / 2));
  });
  if (duplicate) {
    ++counters_.duplicate_edges;
  } else if (board_ns <= last_decided_edge_ns_) {
    ++counters_.late_edges;
  } else {
    if (last_sequence_ != 0 && sequence > last_sequence_ + 1)
      counters_.sequence_gaps += sequence - last_sequence_ - 1;
    last_sequence_ = std::max(last_sequence_, sequence);
    // Take a free slot, else the oldest decided one, else decide the oldest now.
    EdgeSlot* slot = nullptr;
    for (EdgeSlot& e : edges_) {
      if (!e.used) {
        slot = &e;
        break;
      }
    }
    if (slot == nullptr) {
      EdgeSlot* oldest = &edges_[0];
      for (EdgeSlot& e : edges_) {
        if ((e.decided && !oldest->decided) ||
            (e.decided == oldest->decided && e.board_ns < oldest->board_ns))
          oldest = &e;
      }
      if (!oldest->decided) {
        decide(*oldest);
        last_decided_edge_ns_ = std::max(last_decided_edge_ns_, oldest->board_ns);
      }
      slot = oldest;
    }
    *slot = EdgeSlot{board_ns, sequence, true, false, on_grid(board_ns)};
  }
  decide_ready();
}

void PpsClock::on_receiver_time(const ReceiverTime& message) noexcept {
  ++counters_.messages;
  now_ns_ = std::max(now_ns_, message.arrival_ns);
  if (message.grade == ReceiverTimeGrade::kUnusable) {
    ++counters_.unusable_messages;
    decide_ready();
    return;
  }
  if (message.arrival_ns >= coarse_arrival_ns_) {
    coarse_arrival_ns_ = message.arrival_ns;
    snapshot_.has_coarse = true;
    snapshot_.coarse_board_ns = diff_ns(message.arrival_ns, config_.coarse_latency_ns);
    snapshot_.coarse_gps_ns = message.gps.ns();
  }
  const std::int64_t second_ns = nearest_second_ns(message.gps.ns());
  if (message.grade == ReceiverTimeGrade::kCoarse) {
    ++counters_.coarse_messages;
  } else if (abs_ns(diff_ns(message.gps.ns(), second_ns)) > config_.second_tolerance_ns) {
    ++counters_.off_second_messages;
  } else if (std::any_of(edges_.begin(), edges_.end(), [&](const EdgeSlot& e) {
               return e.used && e.decided && in_window(e.board_ns, message.arrival_ns);
             })) {
    ++counters_.late_messages;
  } else {
    MessageSlot* slot = nullptr;
    for (MessageSlot& m : messages_) {
      if (!m.used) {
        slot = &m;
        break;
      }
    }
    if (slot == nullptr) {
      slot = &*std::min_element(
          messages_.begin(), messages_.end(),
          [](const MessageSlot& a, const MessageSlot& b) { return a.arrival_ns < b.arrival_ns; });
      ++counters_.message_overflow;
    }
    if (slot->used && !slot->matched)
      ++counters_.unmatched_messages;
    *slot =
        MessageSlot{message.arrival_ns, second_ns, message.receiver_clock_offset_ns, true, false};
  }
  decide_ready();
}

void PpsClock::advance(std::int64_t now_ns) noexcept {
  now_ns_ = std::max(now_ns_, now_ns);
  decide_ready();
}

void PpsClock::decide_ready() noexcept {
  for (;;) {
    EdgeSlot* next = nullptr;
    for (EdgeSlot& e : edges_) {
      if (e.used && !e.decided && diff_ns(now_ns_, e.board_ns) >= config_.max_latency_ns &&
          (next == nullptr || e.board_ns < next->board_ns))
        next = &e;
    }
    if (next == nullptr)
      break;
    decide(*next);
    next->decided = true;
    last_decided_edge_ns_ = std::max(last_decided_edge_ns_, next->board_ns);
  }
  drop_old_messages();
}

void PpsClock::drop_old_messages() noexcept {
  // A message matters until every edge whose window could hold it is decided;
  // an edge matters while messages could fall into its window.
  const std::int64_t horizon_ns = diff_ns(now_ns_, 2 * config_.max_latency_ns);
  for (MessageSlot& m : messages_) {
    if (m.used && m.arrival_ns < horizon_ns) {
      m.used = false;
      if (!m.matched)
        ++counters_.unmatched_messages;  // no edge's window held it (e.g. PPS lost)
    }
  }
  for (EdgeSlot& e : edges_) {
    if (e.used && e.decided && e.board_ns < horizon_ns)
      e.used = false;
  }
}

void PpsClock::decide(const EdgeSlot& edge) noexcept {
  int candidates = 0;
  bool ambiguous = false;
  bool claimed = false;  // a message of this off-grid edge belongs to an on-grid edge
  std::int64_t second_ns = 0;
  std::int64_t offset_ns = 0;
  for (MessageSlot& m : messages_) {
    if (!m.used || !in_window(edge.board_ns, m.arrival_ns))
      continue;
    m.matched = true;
    const int owners = edges_in_window(m.arrival_ns);
    if (!edge.on_grid && owners > 0)
      claimed = true;
    if (owners > 1)
      ambiguous = true;
    if (candidates == 0) {
      second_ns = m.second_ns;
      offset_ns = m.receiver_clock_offset_ns;
    } else if (m.second_ns != second_ns) {
      ambiguous = true;
    }
    ++candidates;
  }
  if (claimed) {
    // Off the predicted second grid while an edge on it owns the message: a glitch.
    ++counters_.spurious_edges;
    return;
  }
  if (ambiguous) {
    ++counters_.ambiguous_pairs;
    return;
  }
  if (candidates > 0) {
    counters_.duplicate_messages += static_cast<std::uint64_t>(candidates - 1);
    ++counters_.paired_edges;
    last_offset_ns_ = offset_ns;
    measure(edge.board_ns, diff_ns(second_ns, offset_ns), false);
    return;
  }
  // No message: the second nearest to the prediction, when that is good enough.
  if (snapshot_.has_fine) {
    const double d_ns = static_cast<double>(diff_ns(edge.board_ns, snapshot_.anchor_board_ns));
    const double dg_ns =
        (d_ns - snapshot_.offset_ns) / (1.0 + snapshot_.drift_ns_per_s / kNsPerSecondD);
    if (snapshot_.fine_sigma_ns(dg_ns / kNsPerSecondD) < config_.infer_max_sigma_ns) {
      const std::int64_t predicted_gps_ns = add_ns(snapshot_.anchor_gps_ns, round_to_ns(dg_ns));
      ++counters_.inferred_edges;
      measure(
          edge.board_ns,
          diff_ns(nearest_second_ns(add_ns(predicted_gps_ns, last_offset_ns_)), last_offset_ns_),
          true);
      return;
    }
  }
  ++counters_.unpaired_edges;
}

void PpsClock::initialise(std::int64_t board_ns, std::int64_t gps_ns, double drift,
                          double drift_var) noexcept {
  const double r = config_.pps_sigma_ns * config_.pps_sigma_ns;
  snapshot_.has_fine = true;
  snapshot_.converged = false;
  snapshot_.anchor_board_ns = board_ns;
  snapshot_.anchor_gps_ns = gps_ns;
  snapshot_.offset_ns = 0.0;
  snapshot_.drift_ns_per_s = drift;
  snapshot_.covariance = {r, 0.0, drift_var};
  snapshot_.last_accepted_board_ns = board_ns;
  accepted_since_init_ = 1;
  locked_since_ns_ = 0;
  outlier_run_ = 0;
  ++counters_.initialisations;
  ++counters_.accepted_edges;
}

void PpsClock::measure(std::int64_t board_ns, std::int64_t gps_ns, bool inferred) noexcept {
  if (!snapshot_.has_fine) {
    const double drift_sigma = config_.max_drift_ppm * 1e3;  // ns/s
    initialise(board_ns, gps_ns, 0.0, drift_sigma * drift_sigma);
    return;
  }
  PpsClockSnapshot& s = snapshot_;
  const std::int64_t dg_ns = diff_ns(gps_ns, s.anchor_gps_ns);
  const double tau = static_cast<double>(dg_ns) / kNsPerSecondD;
  const double a = std::abs(tau);
  const double q1 = s.q1;
  const double q2 = s.q2;
  const double p00 = s.covariance[0] + 2.0 * tau * s.covariance[1] + tau * tau * s.covariance[2] +
                     q1 * a + q2 * a * a * a / 3.0;
  const double p01 = s.covariance[1] + tau * s.covariance[2] + q2 * tau * a / 2.0;
  const double p11 = s.covariance[2] + q2 * a;
  const double x0 = s.offset_ns + s.drift_ns_per_s * tau;
  const double residual_ns =
      static_cast<double>(diff_ns(diff_ns(board_ns, s.anchor_board_ns), dg_ns)) - x0;
  const double r = config_.pps_sigma_ns * config_.pps_sigma_ns;
  const double innovation_var = p00 + r;
  const double sigma_ns = std::sqrt(innovation_var);
  if (dg_ns <= 0 || std::abs(residual_ns) > config_.gate_sigma * sigma_ns) {
    refuse(board_ns, gps_ns, residual_ns, sigma_ns, inferred, dg_ns <= 0);
    return;
  }
  // Kalman update with H = [1 0].
  const double k0 = p00 / innovation_var;
  const double k1 = p01 / innovation_var;
  const double x0_post = x0 + k0 * residual_ns;
  s.drift_ns_per_s += k1 * residual_ns;
  s.covariance = {p00 - k0 * p00, p01 - k0 * p01, p11 - k1 * p01};
  // Re-anchor at this edge; the whole nanoseconds of x0 move into the anchor.
  const std::int64_t whole_ns = std::llround(x0_post);
  s.anchor_board_ns = add_ns(add_ns(s.anchor_board_ns, dg_ns), whole_ns);
  s.anchor_gps_ns = gps_ns;
  s.offset_ns = x0_post - static_cast<double>(whole_ns);
  s.last_accepted_board_ns = board_ns;

  const std::int64_t seconds = std::llround(tau);
  if (seconds > 1)
    counters_.missed_seconds += static_cast<std::uint64_t>(seconds - 1);
  ++counters_.accepted_edges;
  outlier_run_ = 0;
  ++accepted_since_init_;
  if (!s.converged && accepted_since_init_ >= config_.lock_edges &&
      std::sqrt(s.covariance[0]) < config_.lock_sigma_ns) {
    s.converged = true;
    s.after_step = false;
    locked_since_ns_ = board_ns;
  }
}

void PpsClock::refuse(std::int64_t board_ns, std::int64_t gps_ns, double residual_ns,
                      double sigma_ns, bool inferred, bool stale) noexcept {
  if (inferred) {
    ++counters_.spurious_edges;
    return;
  }
  // A whole number of seconds of GPS time is (1 + x1) seconds of board time.
  const double board_second_ns = kNsPerSecondD + snapshot_.drift_ns_per_s;
  const double whole_s = std::nearbyint(residual_ns / board_second_ns);
  if (stale) {
    ++counters_.stale_pairs;
  } else if (whole_s != 0.0 &&
             std::abs(residual_ns - whole_s * board_second_ns) <= config_.gate_sigma * sigma_ns) {
    ++counters_.wrong_second_pairs;
  } else {
    ++counters_.outlier_edges;
  }
  // Step evidence: consecutive refused paired edges that agree with each other.
  if (outlier_run_ > 0 &&
      std::abs(residual_ns - outlier_run_residual_ns_) <= config_.gate_sigma * sigma_ns) {
    ++outlier_run_;
  } else {
    outlier_run_ = 1;
  }
  outlier_run_residual_ns_ = residual_ns;
  if (outlier_run_ < config_.step_edges)
    return;
  last_step_ = StepEvent{board_ns, residual_ns};
  ++counters_.steps_detected;
  GICI_LOG_WARN("pps clock: step of {:.0f} ns at board time {} ns, re-initialised", residual_ns,
                board_ns);
  const double drift = snapshot_.drift_ns_per_s;
  const double drift_var = snapshot_.covariance[2];
  initialise(board_ns, gps_ns, drift, drift_var);
  snapshot_.after_step = true;
}

}  // namespace gici::timing
