#include "gici/estimator/vision/visual_window.hpp"

#include <Eigen/Geometry>
#include <cmath>

#include "gici/core/logging.hpp"

namespace gici::vision {
namespace {

Eigen::Matrix3d rotation_of(const double* q) noexcept {
  double r[9];
  graph::quaternion_to_rotation(q, r);
  return Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(r);
}

bool same(graph::StateId a, graph::StateId b) noexcept {
  return a.index == b.index && a.generation == b.generation;
}

}  // namespace

int VisualWindow::required_blocks(const VisualWindowConfig& c) noexcept {
  return c.max_landmarks + 3;
}
int VisualWindow::required_residuals(const VisualWindowConfig& c) noexcept {
  return c.max_landmarks * (c.max_keyframes - 1) + 3;
}

VisualWindow::VisualWindow(const VisualWindowConfig& c, ins::AugmentHost& host)
    : config_(c),
      host_(host),
      factors_(c.max_landmarks * (c.max_keyframes - 1)),
      priors_(3),
      huber_(c.huber_sigmas) {
  keyframes_.resize(static_cast<std::size_t>(c.max_keyframes));
  landmarks_.resize(static_cast<std::size_t>(c.max_landmarks));
  observations_.resize(static_cast<std::size_t>(c.max_landmarks) *
                       static_cast<std::size_t>(c.max_keyframes));
  for (std::size_t i = 0; i < landmarks_.size(); ++i)
    landmarks_[i].obs = &observations_[i * static_cast<std::size_t>(c.max_keyframes)];
  previous_.resize(static_cast<std::size_t>(c.max_features_per_frame));
  pending_.resize(static_cast<std::size_t>(c.max_features_per_frame));
  pending_features_.resize(static_cast<std::size_t>(c.max_features_per_frame));
  tracks_.resize(static_cast<std::size_t>(c.max_features_per_frame));
  tri_cameras_.resize(static_cast<std::size_t>(c.max_keyframes));
  tri_xy_.resize(static_cast<std::size_t>(c.max_keyframes));
}

VisualWindow::~VisualWindow() {
  if (graph_ != nullptr)
    host_.set_augment(nullptr);
}

Result<std::unique_ptr<VisualWindow>> VisualWindow::create(const VisualWindowConfig& c,
                                                           ins::AugmentHost& host) {
  if (!(c.focal_px > 0.0) || !(c.keyframe_interval_s > 0.0) || !(c.outlier_px > 0.0) ||
      !(c.huber_sigmas > 0.0) || !(c.td_sigma_s > 0.0) || !std::isfinite(c.td_initial_s) ||
      !c.p_b_c.allFinite() || !c.r_b_c.allFinite())
    return make_error(Errc::kInvalidArgument,
                      "visual window: focal length, keyframe interval, outlier threshold, Huber "
                      "threshold and td sigma must be positive, td and extrinsics finite");
  if (c.max_keyframes < 3 || c.max_landmarks < 1 || c.max_features_per_frame < 1)
    return make_error(Errc::kInvalidArgument,
                      "visual window: max_keyframes {} (at least 3), max_landmarks {}, "
                      "max_features_per_frame {} (at least 1)",
                      c.max_keyframes, c.max_landmarks, c.max_features_per_frame);
  const ins::AugmentRoom room = host.augment_room();
  if (room.states > c.max_keyframes)
    return make_error(Errc::kInvalidArgument,
                      "visual window: max_keyframes {} below the estimator's window {}",
                      c.max_keyframes, room.states);
  if (room.blocks < required_blocks(c) || room.residuals < required_residuals(c))
    return make_error(Errc::kInvalidArgument,
                      "visual window: the estimator has room for {} blocks and {} residuals, "
                      "{} and {} needed",
                      room.blocks, room.residuals, required_blocks(c), required_residuals(c));
  std::unique_ptr<VisualWindow> w(new VisualWindow(c, host));
  host.set_augment(w.get());
  if (w->graph_ == nullptr) {  // e.g. an RTK host before its solver exists
    host.set_augment(nullptr);
    return make_error(Errc::kInvalidArgument,
                      "visual window: the host has no graph yet (create the window after the "
                      "estimator that owns it)");
  }
  Status s = w->init_blocks();
  if (!s.ok())
    return s.error();
  return w;
}

void VisualWindow::attach(graph::Graph& graph) noexcept {
  graph_ = &graph;
}

// Extrinsics and td: stateless blocks, each with its prior (which also keeps
// a block without reprojection factors in the graph).
Status VisualWindow::init_blocks() {
  const Eigen::Quaterniond q(config_.r_b_c);
  // The camera relative to the host's position point (its p blocks).
  const Eigen::Vector3d p_c = config_.p_b_c - host_.position_point_body();
  const double p[3] = {p_c.x(), p_c.y(), p_c.z()};
  const double qv[4] = {q.w(), q.x(), q.y(), q.z()};
  const double td[1] = {config_.td_initial_s};
  auto bp = graph_->add_block({}, graph::BlockKind::kVector, std::span<const double>(p, 3));
  auto bq = graph_->add_block({}, graph::BlockKind::kQuaternion, std::span<const double>(qv, 4));
  auto bt = graph_->add_block({}, graph::BlockKind::kVector, std::span<const double>(td, 1));
  if (!bp || !bq || !bt)
    return make_error(Errc::kOverflow, "visual window: graph blocks exhausted (extrinsics, td)");
  p_bc_ = *bp;
  q_bc_ = *bq;
  td_ = *bt;
  auto prior = [&](graph::BlockId b, graph::BlockKind kind, int ambient, const double* z,
                   double sigma) -> Status {
    graph::SqrtInformation w = graph::SqrtInformation::Zero();
    const int tangent = graph::tangent_size(kind, ambient);
    for (int k = 0; k < tangent; ++k)
      w(k, k) = 1.0 / sigma;
    graph::PseudoMeasurementFactor* f = priors_.acquire();
    if (f == nullptr)
      return make_error(Errc::kOverflow, "visual window: prior factors exhausted");
    GICI_RETURN_IF_ERROR(
        f->set(kind, ambient, std::span<const double>(z, static_cast<std::size_t>(ambient)), w));
    const graph::BlockId ids[1] = {b};
    auto r = graph_->add_residual(f, nullptr, ids, &priors_);
    if (!r)
      return r.error();
    return Status::success();
  };
  // The quaternion tangent is half the rotation angle (block_math.hpp).
  GICI_RETURN_IF_ERROR(
      prior(p_bc_, graph::BlockKind::kVector, 3, p, config_.extrinsic_position_sigma_m));
  GICI_RETURN_IF_ERROR(prior(q_bc_, graph::BlockKind::kQuaternion, 4, qv,
                             0.5 * config_.extrinsic_rotation_sigma_rad));
  GICI_RETURN_IF_ERROR(prior(td_, graph::BlockKind::kVector, 1, td, config_.td_sigma_s));
  GICI_RETURN_IF_ERROR(graph_->set_constant(p_bc_, !config_.estimate_extrinsics));
  GICI_RETURN_IF_ERROR(graph_->set_constant(q_bc_, !config_.estimate_extrinsics));
  GICI_RETURN_IF_ERROR(graph_->set_constant(td_, true));  // freed in complete_keyframe
  return Status::success();
}

double VisualWindow::td_s() const noexcept {
  return graph_->values(td_)[0];
}

int VisualWindow::num_landmarks() const noexcept {
  int n = 0;
  for (const Landmark& l : landmarks_)
    n += l.used ? 1 : 0;
  return n;
}

const VisualWindow::Track* VisualWindow::previous_of(std::uint64_t id) const noexcept {
  for (int i = 0; i < num_previous_; ++i) {
    const Track& p = previous_[static_cast<std::size_t>(i)];
    if (p.id == id)
      return &p;
  }
  return nullptr;
}

// The pending keyframe's image velocities, now that the next frame is here:
// the central difference of its neighbours (z_k+1 - z_k-1) / (t_k+1 - t_k-1),
// free of z_k's own noise; a feature seen on one side only takes that
// side's difference (counted).
void VisualWindow::complete_velocities(BoardTime t, std::span<const FrameFeature> features,
                                       int count) noexcept {
  for (int i = 0; i < num_pending_; ++i) {
    Pending& p = pending_[static_cast<std::size_t>(i)];
    const FrameFeature* next = nullptr;
    for (int j = 0; j < count && next == nullptr; ++j)
      next = features[static_cast<std::size_t>(j)].id == p.feature.id
                 ? &features[static_cast<std::size_t>(j)]
                 : nullptr;
    const double dt_next = (t - pending_t_).to_seconds();
    Eigen::Vector2d v = Eigen::Vector2d::Zero();
    if (next != nullptr && p.has_previous) {
      v = (next->xy - p.previous_xy) / (dt_next + p.previous_dt_s);
    } else if (next != nullptr) {
      v = (next->xy - p.feature.xy) / dt_next;
      ++counters_.velocities_one_sided;
    } else if (p.has_previous) {
      v = (p.feature.xy - p.previous_xy) / p.previous_dt_s;
      ++counters_.velocities_one_sided;
    }
    tracks_[static_cast<std::size_t>(i)] = FeatureTrack{p.feature.xy, v};
    pending_features_[static_cast<std::size_t>(i)] = p.feature;
  }
}

Status VisualWindow::add_frame(BoardTime t, std::span<const FrameFeature> features) {
  if (have_frame_ && !(t > last_t_)) {
    ++counters_.frames_refused;
    return make_error(Errc::kOutOfRange, "visual window: frame at {:.3f} s not after {:.3f} s",
                      t.since_epoch().to_seconds(), last_t_.since_epoch().to_seconds());
  }
  for (const FrameFeature& f : features) {
    if (!f.xy.allFinite() || !(f.sigma_px > 0.0) || !std::isfinite(f.sigma_px)) {
      ++counters_.frames_refused;
      return make_error(Errc::kInvalidArgument,
                        "visual window: frame at {:.3f} s: feature {} not finite or sigma {} px "
                        "not positive",
                        t.since_epoch().to_seconds(), f.id, f.sigma_px);
    }
  }
  ++counters_.frames;
  int count = static_cast<int>(features.size());
  if (count > config_.max_features_per_frame) {
    counters_.features_over_capacity +=
        static_cast<std::uint64_t>(count - config_.max_features_per_frame);
    count = config_.max_features_per_frame;
  }
  if (num_pending_ >= 0) {  // the previous frame was a keyframe: complete it
    complete_velocities(t, features, count);
    const int n = num_pending_;
    num_pending_ = -1;
    complete_keyframe(
        pending_slot_,
        std::span<const FrameFeature>(pending_features_.data(), static_cast<std::size_t>(n)), n);
  }
  Status s = Status::success();
  const double dt = have_frame_ ? (t - last_t_).to_seconds() : 0.0;
  if (!have_keyframe_ || (t - last_keyframe_t_).to_seconds() >= config_.keyframe_interval_s - 1e-6)
    s = begin_keyframe(t);
  if (pending_slot_ >= 0) {
    for (int i = 0; i < count; ++i) {
      const FrameFeature& f = features[static_cast<std::size_t>(i)];
      const Track* prev = dt > 0.0 ? previous_of(f.id) : nullptr;
      pending_[static_cast<std::size_t>(i)] =
          Pending{f, prev != nullptr, prev != nullptr ? prev->xy : Eigen::Vector2d::Zero(), dt};
    }
    num_pending_ = count;
    pending_t_ = t;
  }
  for (int i = 0; i < count; ++i) {
    const FrameFeature& f = features[static_cast<std::size_t>(i)];
    previous_[static_cast<std::size_t>(i)] = Track{f.id, f.xy};
  }
  num_previous_ = count;
  have_frame_ = true;
  last_t_ = t;
  return s;
}

// A keyframe's state is taken with its frame (states are appended in time);
// its observations wait for the next frame (complete_velocities).
Status VisualWindow::begin_keyframe(BoardTime t) {
  pending_slot_ = -1;
  int slot = -1;
  for (int i = 0; i < config_.max_keyframes && slot < 0; ++i)
    slot = keyframes_[static_cast<std::size_t>(i)].used ? -1 : i;
  // At stamp - td_initial whatever td's estimate: the estimate does not
  // feed back into where states are placed.
  const BoardTime state_t = t - Duration::from_ns(std::llround(config_.td_initial_s * 1e9));
  if (!host_.has_attitude()) {
    ++counters_.frames_before_states;
    return Status::success();
  }
  if (slot < 0) {
    ++counters_.keyframes_refused;
    return make_error(Errc::kOverflow, "visual window: all {} keyframe slots in use",
                      config_.max_keyframes);
  }
  // May marginalise the oldest state first (before_marginalize).
  auto state = host_.state_for(state_t);
  if (!state) {
    ++counters_.keyframes_refused;
    GICI_LOG_WARN("visual window: keyframe at {:.3f} s: {}", t.since_epoch().to_seconds(),
                  state.error().message());
    return Status::success();
  }
  // td0: the offset from the frame's stamp back to its state's time
  // (td_initial where the host places the state where asked; a host with
  // states at GNSS epochs adds the frame-to-epoch gap).
  Keyframe& kf = keyframes_[static_cast<std::size_t>(slot)];
  kf = Keyframe{true, state->state, state->p, state->q, t, (t - state->t).to_seconds()};
  ++num_keyframes_;
  ++counters_.keyframe_states;
  have_keyframe_ = true;
  last_keyframe_t_ = t;
  pending_slot_ = slot;
  return Status::success();
}

void VisualWindow::complete_keyframe(int slot, std::span<const FrameFeature> features, int count) {
  pending_slot_ = -1;
  const Keyframe& kf = keyframes_[static_cast<std::size_t>(slot)];
  if (!kf.used)  // marginalised before its observations came
    return;
  ++counters_.keyframes;
  const BoardTime t = kf.t;

  // td is held until the estimator navigates and the window has settled.
  if (config_.estimate_td && !td_free_ && host_.navigating() &&
      counters_.keyframes >= static_cast<std::uint64_t>(config_.td_after_keyframes))
    td_free_ = graph_->set_constant(td_, false).ok();
  for (int i = 0; i < count; ++i) {
    const FrameFeature& f = features[static_cast<std::size_t>(i)];
    Landmark* l = find_or_create(f.id);
    if (l == nullptr || l->num_obs >= config_.max_keyframes)
      continue;
    Observation& o = l->obs[l->num_obs++];
    o = Observation{slot, tracks_[static_cast<std::size_t>(i)], f.sigma_px, {}, nullptr};
    if (l->triangulated && l->num_obs > 1) {
      if (!add_factor(*l, o).ok())
        --l->num_obs;
    }
  }
  for (Landmark& l : landmarks_) {
    if (l.used && !l.triangulated && l.num_obs >= 2 &&
        keyframes_[static_cast<std::size_t>(l.obs[l.num_obs - 1].keyframe)].t == t)
      try_triangulate(l);
  }
  solve();
  if (screen_outliers() > 0)
    solve();
}

VisualWindow::Landmark* VisualWindow::find_or_create(std::uint64_t id) {
  Landmark* free_slot = nullptr;
  for (Landmark& l : landmarks_) {
    if (l.used && l.id == id)
      return &l;
    if (!l.used && free_slot == nullptr)
      free_slot = &l;
  }
  if (free_slot == nullptr) {
    ++counters_.landmarks_no_room;
    return nullptr;
  }
  free_slot->used = true;
  free_slot->triangulated = false;
  free_slot->id = id;
  free_slot->rho = {};
  free_slot->num_obs = 0;
  ++counters_.landmarks_created;
  return free_slot;
}

CameraPose VisualWindow::camera_of(int keyframe) const noexcept {
  const Keyframe& kf = keyframes_[static_cast<std::size_t>(keyframe)];
  const Eigen::Map<const Eigen::Vector3d> p(graph_->values(kf.p));
  const Eigen::Map<const Eigen::Vector3d> p_bc(graph_->values(p_bc_));
  return camera_pose(p, rotation_of(graph_->values(kf.q)), p_bc,
                     rotation_of(graph_->values(q_bc_)));
}

void VisualWindow::try_triangulate(Landmark& l) {
  for (int k = 0; k < l.num_obs; ++k) {
    tri_cameras_[static_cast<std::size_t>(k)] = camera_of(l.obs[k].keyframe);
    tri_xy_[static_cast<std::size_t>(k)] = l.obs[k].track.xy;
  }
  const auto n = static_cast<std::size_t>(l.num_obs);
  auto tri =
      triangulate(std::span<const CameraPose>(tri_cameras_.data(), n),
                  std::span<const Eigen::Vector2d>(tri_xy_.data(), n), config_.triangulation);
  if (!tri) {
    ++counters_.triangulations_refused;
    return;
  }
  auto rho = anchor_inverse_depth(tri->p_w, tri_cameras_[0], config_.triangulation.min_depth_m);
  if (!rho) {
    ++counters_.triangulations_refused;
    return;
  }
  const double value[1] = {*rho};
  auto b = graph_->add_block({}, graph::BlockKind::kVector, std::span<const double>(value, 1));
  if (!b) {
    ++counters_.landmarks_no_room;
    return;
  }
  l.rho = *b;
  l.triangulated = true;
  ++counters_.landmarks_triangulated;
  int kept = 1;
  for (int k = 1; k < l.num_obs; ++k) {
    l.obs[kept] = l.obs[k];
    if (add_factor(l, l.obs[kept]).ok())
      ++kept;
  }
  l.num_obs = kept;
  if (kept < 2)
    remove_landmark(l);
}

Status VisualWindow::add_factor(Landmark& l, Observation& o) {
  ReprojectionFactor* f = factors_.acquire();
  if (f == nullptr)
    return make_error(Errc::kOverflow, "visual window: reprojection factors exhausted");
  const Keyframe& kf = keyframes_[static_cast<std::size_t>(o.keyframe)];
  const Observation& a = l.obs[0];
  const Keyframe& akf = keyframes_[static_cast<std::size_t>(a.keyframe)];
  // The anchor's bearing is corrected to its own state's time by its td0;
  // the factor has one td0, the observer's: the anchor's velocity term then
  // carries the difference of the two td0, which is a fraction of a
  // millisecond once td has settled.
  FeatureTrack anchor = a.track;
  anchor.xy += anchor.velocity_per_s * (kf.td0_s - akf.td0_s);
  Status s = f->set(anchor, o.track, kf.td0_s, config_.focal_px, o.sigma_px);
  if (!s.ok()) {
    factors_.release(f);
    return s;
  }
  const graph::BlockId ids[8] = {akf.p, akf.q, kf.p, kf.q, p_bc_, q_bc_, l.rho, td_};
  auto r = graph_->add_residual(f, &huber_, ids, &factors_);
  if (!r)
    return r.error();
  o.residual = *r;
  o.factor = f;
  ++counters_.observations_added;
  return Status::success();
}

void VisualWindow::remove_factors(Landmark& l) noexcept {
  for (int k = 0; k < l.num_obs; ++k) {
    if (l.obs[k].residual.valid())
      (void)graph_->remove_residual(l.obs[k].residual);
    l.obs[k].residual = {};
    l.obs[k].factor = nullptr;
  }
}

void VisualWindow::remove_landmark(Landmark& l) noexcept {
  remove_factors(l);
  if (l.triangulated && graph_->alive(l.rho))
    (void)graph_->remove_block(l.rho);
  l.used = false;
  l.triangulated = false;
  l.num_obs = 0;
}

int VisualWindow::screen_outliers() noexcept {
  int removed = 0;
  double const* params[8];
  params[4] = graph_->values(p_bc_);
  params[5] = graph_->values(q_bc_);
  params[7] = graph_->values(td_);
  for (Landmark& l : landmarks_) {
    if (!l.used || !l.triangulated)
      continue;
    if (!(graph_->values(l.rho)[0] > 0.0)) {
      remove_landmark(l);
      ++counters_.landmarks_removed;
      continue;
    }
    const Keyframe& akf = keyframes_[static_cast<std::size_t>(l.obs[0].keyframe)];
    params[0] = graph_->values(akf.p);
    params[1] = graph_->values(akf.q);
    params[6] = graph_->values(l.rho);
    int kept = 1;
    for (int k = 1; k < l.num_obs; ++k) {
      Observation& o = l.obs[k];
      const Keyframe& kf = keyframes_[static_cast<std::size_t>(o.keyframe)];
      params[2] = graph_->values(kf.p);
      params[3] = graph_->values(kf.q);
      double r[2];
      const bool ok = o.factor->Evaluate(params, r, nullptr);
      const double px = Eigen::Map<const Eigen::Vector2d>(r).norm() * o.sigma_px;
      if (!ok || !(px <= config_.outlier_px)) {
        (void)graph_->remove_residual(o.residual);
        ++counters_.outliers_removed;
        ++removed;
        continue;
      }
      l.obs[kept++] = o;
    }
    l.num_obs = kept;
    if (kept < 2) {
      remove_landmark(l);
      ++counters_.landmarks_removed;
    }
  }
  return removed;
}

Status VisualWindow::before_marginalize(graph::StateId oldest) noexcept {
  int slot = -1;
  for (int i = 0; i < config_.max_keyframes && slot < 0; ++i) {
    const Keyframe& kf = keyframes_[static_cast<std::size_t>(i)];
    slot = kf.used && same(kf.state, oldest) ? i : -1;
  }
  if (slot < 0)
    return Status::success();
  int failed = 0;
  for (Landmark& l : landmarks_) {
    if (!l.used || l.num_obs == 0 || l.obs[0].keyframe != slot)
      continue;
    ++counters_.observations_dropped;
    if (l.num_obs < 3) {  // one observation left: nothing to constrain
      remove_landmark(l);
      ++counters_.landmarks_retired;
      continue;
    }
    if (!l.triangulated) {
      for (int k = 1; k < l.num_obs; ++k)
        l.obs[k - 1] = l.obs[k];
      --l.num_obs;
      continue;
    }
    // The point from the old anchor, then its inverse depth in the new one.
    const CameraPose a = camera_of(slot);
    const double rho = graph_->values(l.rho)[0];
    const Eigen::Vector3d b(l.obs[0].track.xy.x(), l.obs[0].track.xy.y(), 1.0);
    remove_factors(l);
    for (int k = 1; k < l.num_obs; ++k)
      l.obs[k - 1] = l.obs[k];
    --l.num_obs;
    auto new_rho = rho > 0.0 ? anchor_inverse_depth(a.r_w_c * (b / rho) + a.p_w_c,
                                                    camera_of(l.obs[0].keyframe),
                                                    config_.triangulation.min_depth_m)
                             : Result<double>(make_error(Errc::kOutOfRange, "behind"));
    if (!new_rho) {
      remove_landmark(l);
      ++counters_.landmarks_retired;
      continue;
    }
    graph_->values(l.rho)[0] = *new_rho;
    int kept = 1;
    for (int k = 1; k < l.num_obs; ++k) {
      l.obs[kept] = l.obs[k];
      if (add_factor(l, l.obs[kept]).ok())
        ++kept;
      else
        ++failed;
    }
    l.num_obs = kept;
    if (kept < 2) {
      remove_landmark(l);
      ++counters_.landmarks_retired;
      continue;
    }
    ++counters_.landmarks_reanchored;
  }
  keyframes_[static_cast<std::size_t>(slot)].used = false;
  --num_keyframes_;
  if (failed > 0)
    return make_error(Errc::kOverflow,
                      "visual window: {} reprojection factors not re-added at re-anchoring",
                      failed);
  return Status::success();
}

void VisualWindow::solve() {
  host_.solve();
  ++counters_.solves;
}

}  // namespace gici::vision
