// Visual-inertial window: camera keyframes as states of an INS estimator's
// graph (an ins::AugmentHost, through ins::StateAugment), landmarks as
// inverse depths anchored in a keyframe (visual_factors.hpp) and one
// reprojection factor per observation. On the loosely coupled estimator
// (GNSS solutions + IMU) this is SRR: GNSS solution + raw IMU + raw camera.
//
// Input: frames as feature lists, {t (camera stamp), features: id,
// normalised undistorted (x, y), pixel sigma} (VisualFrontend's
// FrameFeatures give id and normalised coordinates). Each feature's image
// velocity (for the time offset) is the backward difference with the
// previous frame that had its id.
//
// Keyframes: a frame keyframe_interval_s or more after the previous
// keyframe. The host gives it a state for t - td (td: the time offset
// estimated at that moment; AugmentHost::state_for). LC places the state
// there; a host with states at GNSS epochs gives its newest epoch's state.
// The keyframe keeps td0 = t - (its state's time): each observation's
// bearing is moved by its image velocity x (td - td0) to the state's time.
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
// Known limit: with estimate_td (td freed once the estimator navigates and
// td_after_keyframes keyframes have passed) the simulated drive of
// vision_window_test.cpp takes td from 0 to -25 ms instead of +8 ms; until
// that is understood td is held at td_initial_s by default.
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
  std::uint64_t keyframes = 0;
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

  VisualWindow(const VisualWindowConfig& config, ins::AugmentHost& host);
  Status init_blocks();
  Status add_keyframe(BoardTime t, std::span<const FrameFeature> features, int count);
  Landmark* find_or_create(std::uint64_t id);
  void try_triangulate(Landmark& l);
  Status add_factor(Landmark& l, Observation& o);
  void remove_factors(Landmark& l) noexcept;
  void remove_landmark(Landmark& l) noexcept;
  int screen_outliers() noexcept;
  CameraPose camera_of(int keyframe) const noexcept;
  Eigen::Vector2d velocity_of(std::uint64_t id, const Eigen::Vector2d& xy,
                              double dt) const noexcept;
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
  std::vector<Track> previous_, current_;
  std::vector<FeatureTrack> tracks_;  // this frame's, by feature index
  int num_previous_ = 0;
  bool have_frame_ = false;
  BoardTime last_t_, last_keyframe_t_;
  bool have_keyframe_ = false;
  bool td_free_ = false;
  std::vector<CameraPose> tri_cameras_;
  std::vector<Eigen::Vector2d> tri_xy_;
};

}  // namespace gici::vision
