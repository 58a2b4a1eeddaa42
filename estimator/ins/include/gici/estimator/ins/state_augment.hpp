// A hook through which another part of the estimator (the visual window,
// estimator/vision) adds its own blocks and residuals to the loosely coupled
// estimator's graph, without the INS knowing what they are.
//
// The LC estimator calls attach() once, when the augment is set, with its
// graph; the augment then adds its blocks (landmarks, extrinsics, time
// offset) and residuals on the estimator's state blocks (position and
// attitude of a state: graph state_blocks(s)[0] and [1]). It asks for states
// of its own with LcEstimator::add_state_at() (an IMU-only state at a given
// time, e.g. a camera keyframe).
//
// Before the oldest state is marginalised, before_marginalize() is called:
// the augment either takes its residuals on that state out (re-anchoring its
// own blocks elsewhere) or leaves them for the graph to marginalise (their
// blocks then join the prior's kept set, which must stay within the graph's
// max_marginal_dimension). Whatever it does must not fail the estimator: an
// error is counted by the estimator (augment_errors) and the
// marginalisation goes on.
#pragma once

#include "gici/core/result.hpp"
#include "gici/estimator/graph/graph.hpp"

namespace gici::ins {

class StateAugment {
 public:
  virtual void attach(graph::Graph& graph) noexcept = 0;
  virtual Status before_marginalize(graph::StateId oldest) noexcept = 0;

 protected:
  ~StateAugment() = default;
};

}  // namespace gici::ins
