// Visual-inertial window: camera keyframes as states of an INS estimator's
// graph (an ins::AugmentHost, through ins::StateAugment), landmarks as
// inverse depths anchored in a keyframe (visual_factors.hpp) and one
// reprojection factor per observation. On the loosely coupled estimator
// (GNSS solutions + IMU) this is SRR: GNSS solution + raw IMU + raw camera.
//
// Input: frames as feature lists, {t (camera stamp), features: id,
// normalised undistorted (x, y), pixel sigma} (VisualFrontend's
// FrameFeatures give id and normalised coordinates).
//
// Image velocity (for the time offset): the central difference over the
// keyframe's neighbouring frames, (z_k+1 - z_k-1) / (t_k+1 - t_k-1). It
// carries none of z_k's own noise: a backward difference (z_k - z_k-1) does,
// and the factor's residual z_k + v (td - td0) - proj then correlates v's
// error with z_k's, which biases td by about -sigma^2 / dt over the squared
// flow (-30 ms at 0.5 px on the drive of vision_window_test.cpp). Its error
// is second order in the frame interval (the flow's acceleration). The
// price: a keyframe's observations wait for the next frame (one frame
// interval; the keyframe's state is taken with its own frame, so states
// stay in time order); a feature seen on one side only takes that side's
// difference (counted, velocities_one_sided). An IMU-predicted flow would
// need each feature's depth, which a new landmark does not have.
//
// Keyframes: a frame keyframe_interval_s or more after the previous
// keyframe. The host gives it a state for t - td_initial
// (AugmentHost::state_for), whatever td's estimate: placing states at the
// current estimate fed each window's error into the next window's states
// and td drifted by tens of milliseconds. LC places the state there; a host
// with states at GNSS epochs gives its newest epoch's state. The keyframe
// keeps td0 = t - (its state's time): each observation's bearing is moved
// by its image velocity x (td - td0) to the state's time.
// The extrinsic position block holds the camera relative to the host's
// position point (AugmentHost::position_point_body: LC's body origin, an
// antenna). Before the host has attitude (alignment, heading) frames are
// counted and only feed the velocities.
//
// Landmarks: a feature id seen in a keyframe gets a landmark slot, anchored
// in the first keyframe of the window that saw it (its observation fixes the
// bearing). Once it has two or more keyframe observations, it is
// triangulated from the window's current poses (triangulation.hpp); a
// refusal (low parallax: standing still, pure rotation) is counted and tried
// again at the next keyframe. Triangulated: rho becomes a block and every
// observation but the anchor's a ReprojectionFactor with a Huber loss
// (huber_sigmas, in pixel sigmas) on p, q of anchor and observer, the
// extrinsics p_bc, q_bc (constant by default; estimate_extrinsics puts them
// free with a prior) and td (one block, free with a prior of td_sigma_s by
// estimate_td, else constant).
//
// Time offset: with estimate_td, td is freed once the estimator navigates
// and td_after_keyframes keyframes have passed. It is observable only when
// the image flow changes within the window (a constant-rate motion shifts
// every keyframe alike, which the window's attitude absorbs): on the
// weaving drive of vision_window_test.cpp (yaw rate and speed changing all
// the time, 0.5 px noise, a 30-state window) it goes from 0 to the true
// 8 ms within a second and stays within 1.2 ms of it. Known limit: td's
// information leaves with each marginalised keyframe (the landmarks are
// re-anchored, not marginalised), so the estimate is the current window's
// alone and swings from keyframe to keyframe; on a constant-rate drive it
// is barely observable (it swings by +-10 ms about its start) and td is
// held at td_initial_s by default: free from 8 ms on the 40 s outage drive
// it ends at 21 ms and SRR's yaw at the end of the outage is 0.15 deg
// against 0.017 deg held.
//
// After each keyframe's solve: observations whose reprojection error exceeds
// outlier_px are removed (counted); a landmark left with fewer than two
// observations, or with rho <= 0 (behind its anchor), is removed (counted),
// and the window solved again.
//
// Marginalisation of the oldest keyframe: its landmarks are re-anchored,
// not marginalised. Every factor of such a landmark is removed, the point
// (from the current rho and anchor pose) re-expressed as the inverse depth
// in its next observing keyframe, and the factors re-added from there (a
// landmark left with one observation is removed). The prior then keeps only
// what the estimator's own factors give (its dimension stays LC's, two
// states, whatever the number of landmarks; a prior over every landmark's
// keyframes would grow with the window and cost an eigen-decomposition of
// its size per marginalisation). The price: the oldest keyframe's
// observations leave without their information (counted,
// observations_dropped).
//
// Memory: keyframe, landmark and observation stores, the factor pool and
// the frame buffers are sized at create(); add_frame() allocates nothing of
// ours (Ceres allocates per residual block added and inside Solve).
// Solves run within the estimator's graph budget (max_iterations,
// max_solver_time_s).
#pragma once

#include <ceres/loss_function.h>

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "gici/core/result.hpp"
#include "gici/core/time.hpp"
#include "gici/estimator/graph/factors.hpp"
#include "gici/estimator/ins/loose_coupling.hpp"
#include "gici/estimator/ins/state_augment.hpp"
#include "gici/estimator/vision/triangulation.hpp"
#include "gici/estimator/vision/visual_factors.hpp"

namespace gici::vision {

struct FrameFeature {
  std::uint64_t id = 0;
  Eigen::Vector2d xy = Eigen::Vector2d::Zero();  // normalised, undistorted
  double sigma_px = 1.0;
};

struct VisualWindowConfig {
  double focal_px = 460.0;
  // Camera -> body: camera origin in the body, rotation camera -> body.
  Eigen::Vector3d p_b_c = Eigen::Vector3d::Zero();
  Eigen::Matrix3d r_b_c = Eigen::Matrix3d::Identity();
  bool estimate_extrinsics = false;
  double extrinsic_position_sigma_m = 0.02;
  double extrinsic_rotation_sigma_rad = 0.01;
  bool estimate_td = false;  // see the known limit above
  double td_initial_s = 0.0;
  double td_sigma_s = 0.02;
  int td_after_keyframes = 20;  // td held until this many keyframes, navigating
  double keyframe_interval_s = 0.2;
  // Stores.
  int max_keyframes = 32;  // keyframes alive at once (at least the estimator's window)
  int max_landmarks = 150;
  int max_features_per_frame = 200;
  TriangulationConfig triangulation;
  double huber_sigmas = 2.0;  // Huber threshold on the whitened residual
  double outlier_px = 3.0;    // reprojection error beyond which an observation goes
};

struct VisualWindowCounters {
  std::uint64_t frames = 0;
  std::uint64_t frames_refused = 0;          // bad input (named in the error)
  std::uint64_t frames_before_states = 0;    // keyframes due before the estimator had states
  std::uint64_t features_over_capacity = 0;  // beyond max_features_per_frame: left out
  std::uint64_t keyframe_states = 0;         // states taken (with the keyframe's frame)
  std::uint64_t keyframes = 0;          // completed (observations added, solved) at the next frame
  std::uint64_t keyframes_refused = 0;  // the estimator refused the state (logged)
  std::uint64_t landmarks_created = 0;
  std::uint64_t landmarks_no_room = 0;  // store full: feature left out
  std::uint64_t landmarks_triangulated = 0;
  std::uint64_t triangulations_refused = 0;  // attempts (low parallax, behind, degenerate)
  std::uint64_t observations_added = 0;      // reprojection factors
  std::uint64_t outliers_removed = 0;
  std::uint64_t landmarks_removed = 0;     // too few observations or behind the camera
  std::uint64_t landmarks_reanchored = 0;  // at the marginalisation of their anchor
  std::uint64_t landmarks_retired = 0;     // left with one observation at a marginalisation
  std::uint64_t observations_dropped = 0;  // the anchors' observations at marginalisation
  std::uint64_t velocities_one_sided = 0;  // keyframe features seen on one side only
  std::uint64_t solves = 0;
};

class VisualWindow final : public ins::StateAugment {
 public:
  // Sets itself as the estimator's augment; the estimator must have been
  // created with room for it (LcConfig::augment_blocks and
  // augment_residuals: required_blocks() and required_residuals()).
  static Result<std::unique_ptr<VisualWindow>> create(const VisualWindowConfig& config,
                                                      ins::AugmentHost& host);
  ~VisualWindow();
  VisualWindow(const VisualWindow&) = delete;
  VisualWindow& operator=(const VisualWindow&) = delete;

  static int required_blocks(const VisualWindowConfig& config) noexcept;
  static int required_residuals(const VisualWindowConfig& config) noexcept;

  // Frames strictly increasing in t, after the IMU has passed t - td.
  Status add_frame(BoardTime t, std::span<const FrameFeature> features);

  [[nodiscard]] double td_s() const noexcept;
  [[nodiscard]] int num_keyframes() const noexcept { return num_keyframes_; }
  [[nodiscard]] int num_landmarks() const noexcept;
  [[nodiscard]] const VisualWindowCounters& counters() const noexcept { return counters_; }

  void attach(graph::Graph& graph) noexcept override;
  Status before_marginalize(graph::StateId oldest) noexcept override;

 private:
  struct Keyframe {
    bool used = false;
    graph::StateId state;
    graph::BlockId p, q;
    BoardTime t;
    double td0_s = 0.0;
  };
  struct Observation {
    int keyframe = -1;  // slot
    FeatureTrack track;
    double sigma_px = 1.0;
    graph::ResidualId residual;  // none for the anchor or before triangulation
    ReprojectionFactor* factor = nullptr;
  };
  struct Landmark {
    bool used = false;
    bool triangulated = false;
    std::uint64_t id = 0;
    graph::BlockId rho;
    int num_obs = 0;  // obs[0] is the anchor
    Observation* obs = nullptr;
  };
  struct Track {  // a feature of the previous frame
    std::uint64_t id = 0;
    Eigen::Vector2d xy = Eigen::Vector2d::Zero();
  };
  struct Pending {  // a feature of the keyframe waiting for the next frame
    FrameFeature feature;
    bool has_previous = false;
    Eigen::Vector2d previous_xy = Eigen::Vector2d::Zero();
    double previous_dt_s = 0.0;
  };

  VisualWindow(const VisualWindowConfig& config, ins::AugmentHost& host);
  Status init_blocks();
  Status begin_keyframe(BoardTime t);
  void complete_keyframe(int slot, std::span<const FrameFeature> features, int count);
  Landmark* find_or_create(std::uint64_t id);
  void try_triangulate(Landmark& l);
  Status add_factor(Landmark& l, Observation& o);
  void remove_factors(Landmark& l) noexcept;
  void remove_landmark(Landmark& l) noexcept;
  int screen_outliers() noexcept;
  CameraPose camera_of(int keyframe) const noexcept;
  const Track* previous_of(std::uint64_t id) const noexcept;
  void complete_velocities(BoardTime t, std::span<const FrameFeature> features, int count) noexcept;
  void solve();

  VisualWindowConfig config_;
  ins::AugmentHost& host_;
  graph::Graph* graph_ = nullptr;
  VisualWindowCounters counters_;
  graph::BlockId p_bc_, q_bc_, td_;
  graph::FactorPool<ReprojectionFactor> factors_;
  graph::FactorPool<graph::PseudoMeasurementFactor> priors_;
  ceres::HuberLoss huber_;
  std::vector<Keyframe> keyframes_;
  int num_keyframes_ = 0;
  std::vector<Landmark> landmarks_;
  std::vector<Observation> observations_;  // max_landmarks x max_keyframes
  std::vector<Track> previous_;
  std::vector<Pending> pending_;
  std::vector<FrameFeature> pending_features_;
  std::vector<FeatureTrack> tracks_;  // the pending keyframe's, by feature index
  int num_previous_ = 0;
  int num_pending_ = -1;   // -1: no keyframe pending
  int pending_slot_ = -1;  // its keyframe slot
  BoardTime pending_t_;
  bool have_frame_ = false;
  BoardTime last_t_, last_keyframe_t_;
  bool have_keyframe_ = false;
  bool td_free_ = false;
  std::vector<CameraPose> tri_cameras_;
  std::vector<Eigen::Vector2d> tri_xy_;
};

}  // namespace gici::vision
