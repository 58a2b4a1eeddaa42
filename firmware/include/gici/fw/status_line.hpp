// The firmware's running status on the log: at most one line per interval of
// GPS time, written from the estimator thread after an epoch's SPP solve,
//
//   status 2009-04-10 02:13:05 GPST | SPP ok 8 sats G7 R1 HDOP 1.1 sd H 1.9 V 3.4 m
//     | GNSS/INS navigating, clock locked | vs reference H 0.42 V 0.61 m
//
// (one line): the SPP solution and its formal accuracy (the position
// covariance rotated to east-north-up: sd H = sqrt(var E + var N)), the
// GNSS/INS status and the clock model's quality when the run has an IMU, and
// — when a reference track was given (the simulator's truth.pos in a replay
// folder) — the error of the newest GNSS/INS epoch solution (or of the SPP
// without an IMU) against it, interpolated to its time. Without a reference,
// the SPP's difference to the receiver's own fix of the same epoch (BESTPOS)
// when the stream carries one: the receiver sends it after the epoch's
// observations, so once a fix has been seen a due line waits for the fix of
// its epoch (or for the next epoch, or flush(), whichever comes first).
//
// Everything is formatted into a fixed buffer and posted to the asynchronous
// logger (shorter than its 250-character inline buffer), so a line allocates
// nothing; the reference track is loaded before the run.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "gici/core/result.hpp"
#include "gici/core/time.hpp"
#include "gici/estimator/gnss/spp.hpp"

namespace gici::fw {

class NavStage;

// Positions of a reference trajectory in time order (ECEF), interpolated
// linearly between its epochs; no extrapolation.
class ReferenceTrack {
 public:
  // An RTKLIB-style .pos file (drivers/solution): the simulator's truth.pos.
  static Result<ReferenceTrack> load(const std::string& path);
  [[nodiscard]] bool at(GpsTime t, Eigen::Vector3d* position_ecef_m) const noexcept;
  [[nodiscard]] const std::string& source() const noexcept { return source_; }
  [[nodiscard]] std::size_t size() const noexcept { return times_.size(); }

 private:
  std::string source_;
  std::vector<GpsTime> times_;
  std::vector<Eigen::Vector3d> positions_;
};

struct StatusLineCounts {
  std::uint64_t lines = 0;
  std::uint64_t epochs = 0;  // epochs offered
};

class StatusLine {
 public:
  // interval_s > 0; `reference` may be null and must outlive this object.
  StatusLine(double interval_s, const ReferenceTrack* reference) noexcept;

  // After the SPP solve of an epoch; `nav` (may be null) is read for the
  // GNSS/INS status, the newest epoch solution and the clock quality.
  void on_epoch(const gnss::SppSolution& spp, const NavStage* nav) noexcept;
  // The receiver's own position fix (BESTPOS), kept for the next line.
  void on_receiver_fix(GpsTime time, const Eigen::Vector3d& position_ecef_m) noexcept;
  // Writes a line still waiting for its receiver fix (at the end of the run).
  void flush() noexcept;

  // Formats the line for this epoch into `out` (size `capacity`, always
  // terminated); returns its length. Used by on_epoch and by tests.
  std::size_t format(const gnss::SppSolution& spp, const NavStage* nav, char* out,
                     std::size_t capacity) const noexcept;

  [[nodiscard]] const StatusLineCounts& counts() const noexcept { return counts_; }

  static constexpr std::size_t kMaxLine = 240;

 private:
  std::int64_t interval_ns_;
  const ReferenceTrack* reference_;
  std::int64_t next_ns_ = INT64_MIN;
  void emit(const gnss::SppSolution& spp, const NavStage* nav) noexcept;
  bool has_receiver_fix_ = false;
  bool pending_ = false;  // pending_spp_ waits for its receiver fix
  gnss::SppSolution pending_spp_;
  const NavStage* pending_nav_ = nullptr;
  GpsTime receiver_fix_time_;
  Eigen::Vector3d receiver_fix_ecef_m_ = Eigen::Vector3d::Zero();
  StatusLineCounts counts_;
};

}  // namespace gici::fw
