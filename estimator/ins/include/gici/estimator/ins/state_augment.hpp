// A hook through which another part of the estimator (the visual window,
// estimator/vision) adds its own blocks and residuals to an INS estimator's
// graph (the loosely coupled estimator, or RTK tight coupling), without the
// INS knowing what they are.
//
// The host (AugmentHost below) calls attach() once, when the augment is set,
// with its graph; the augment then adds its blocks (landmarks, extrinsics,
// time offset) and residuals on the host's state blocks (position and
// attitude, AugmentState). It asks for a state near a time with
// AugmentHost::state_for(): LC adds an IMU-only state at that time; a host
// whose states sit at GNSS epochs gives the newest epoch's state, whose time
// may differ from the one asked for (the augment carries the difference).
//
// Before the oldest state is marginalised, before_marginalize() is called:
// the augment either takes its residuals on that state out (re-anchoring its
// own blocks elsewhere) or leaves them for the graph to marginalise (their
// blocks then join the prior's kept set, which must stay within the graph's
// max_marginal_dimension). Whatever it does must not fail the estimator: an
// error is counted by the estimator (augment_errors) and the
// marginalisation goes on.
#pragma once

#include <Eigen/Core>

#include "gici/core/result.hpp"
#include "gici/core/time.hpp"
#include "gici/estimator/graph/graph.hpp"

namespace gici::ins {

class StateAugment {
 public:
  virtual void attach(graph::Graph& graph) noexcept = 0;
  virtual Status before_marginalize(graph::StateId oldest) noexcept = 0;

 protected:
  ~StateAugment() = default;
};

// A host state for the augment's measurements near a time.
struct AugmentState {
  graph::StateId state;
  graph::BlockId p;  // position (ECEF, m) of the host's reference point (position_point_body)
  graph::BlockId q;  // attitude, body -> ECEF (unit quaternion, w x y z)
  BoardTime t;       // the state's time
};

// The room a host keeps for an augment: its window of states and the graph
// blocks and residuals set aside for the augment.
struct AugmentRoom {
  int states = 0;
  int blocks = 0;
  int residuals = 0;
};

class AugmentHost {
 public:
  [[nodiscard]] virtual AugmentRoom augment_room() const noexcept = 0;
  // The augment (may be null: none) is attached to the host's graph at
  // once; it must outlive the host or be replaced first.
  virtual void set_augment(StateAugment* augment) noexcept = 0;
  // States with an attitude can be given (the heading is set).
  [[nodiscard]] virtual bool has_attitude() const noexcept = 0;
  // The host navigates on its measurements (aligned, coupled, not coasting
  // from the start): when an augment may start estimating what it holds.
  [[nodiscard]] virtual bool navigating() const noexcept = 0;
  // A state for measurements at t (the oldest state may be marginalised
  // first: before_marginalize()).
  virtual Result<AugmentState> state_for(BoardTime t) = 0;
  // The point of the body whose position the state's p block holds (LC:
  // the body origin, zero; RTK: the GNSS antenna, the lever arm).
  [[nodiscard]] virtual Eigen::Vector3d position_point_body() const noexcept = 0;
  // After the augment added residuals: solve now, or with the host's next
  // measurement (a host whose solves follow its GNSS epochs may defer).
  virtual void solve() = 0;

 protected:
  ~AugmentHost() = default;
};

}  // namespace gici::ins
