// Visual factors (estimator/vision): the reprojection factor's Jacobians
// against central differences on the manifold, its residual on a consistent
// configuration, the camera-IMU time offset recovered from moving features,
// and triangulation with its refusals. All data are simulated: landmarks and
// poses drawn from a fixed-seed generator, observations their exact
// projections (plus the stated pixel noise where said).
#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <memory>
#include <random>
#include <vector>

#include "gici/core/alloc_counter.hpp"
#include "gici/core/constants.hpp"
#include "gici/core/geodesy.hpp"
#include "gici/estimator/graph/block_math.hpp"
#include "gici/estimator/vision/triangulation.hpp"
#include "gici/estimator/vision/visual_factors.hpp"
#include "graph_test_util.hpp"

namespace gici::vision {
namespace {

using graph::BlockKind;

constexpr double kFocalPx = 460.0;

std::array<double, 4> packed(const Eigen::Matrix3d& r) {
  const Eigen::Quaterniond q(r);
  return {q.w(), q.x(), q.y(), q.z()};
}
std::array<double, 3> packed(const Eigen::Vector3d& p) {
  return {p.x(), p.y(), p.z()};
}

Eigen::Matrix3d random_rotation(std::mt19937& rng, double max_angle_rad) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Eigen::Vector3d axis = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
  return Eigen::AngleAxisd(max_angle_rad * u(rng), axis).toRotationMatrix();
}

Eigen::Vector2d project(const CameraPose& c, const Eigen::Vector3d& p_w) {
  const Eigen::Vector3d p = c.r_w_c.transpose() * (p_w - c.p_w_c);
  return p.head<2>() / p.z();
}

// The camera looks along body x (forward-left-up body): camera z = body x,
// camera x = -body y, camera y = -body z, then a small mounting rotation.
Eigen::Matrix3d forward_camera(const Eigen::Matrix3d& mounting) {
  Eigen::Matrix3d r_b_c;
  r_b_c << 0, 0, 1, -1, 0, 0, 0, -1, 0;
  return r_b_c * mounting;
}

// The blocks of one factor, in its parameter order.
struct Blocks {
  std::array<double, 3> p_a, p_j, p_bc;
  std::array<double, 4> q_a, q_j, q_bc;
  double rho = 0.1;
  double td = 0.0;
  std::array<double*, 8> pointers() {
    return {p_a.data(), q_a.data(), p_j.data(), q_j.data(), p_bc.data(), q_bc.data(), &rho, &td};
  }
};

struct Scene {
  Eigen::Vector3d p_a, p_j, p_bc;
  Eigen::Matrix3d r_a, r_j, r_bc;
  Eigen::Vector3d landmark_w;
};

Blocks blocks_of(const Scene& s, double rho, double td) {
  Blocks b;
  b.p_a = packed(s.p_a);
  b.q_a = packed(s.r_a);
  b.p_j = packed(s.p_j);
  b.q_j = packed(s.r_j);
  b.p_bc = packed(s.p_bc);
  b.q_bc = packed(s.r_bc);
  b.rho = rho;
  b.td = td;
  return b;
}

// A random anchor pose around `origin`, a landmark 2-30 m in front of its
// camera, an observing pose up to 1.5 m and 0.3 rad away that still sees it.
Scene random_scene(std::mt19937& rng, const Eigen::Vector3d& origin) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Scene s;
  s.p_bc = Eigen::Vector3d(0.1 * u(rng), 0.05 * u(rng), 0.08 * u(rng));
  s.r_bc = forward_camera(random_rotation(rng, 0.1));
  s.p_a = origin + Eigen::Vector3d(u(rng), u(rng), u(rng));
  s.r_a = random_rotation(rng, 3.0);
  const CameraPose ca = camera_pose(s.p_a, s.r_a, s.p_bc, s.r_bc);
  const double depth = 16.0 + 14.0 * u(rng);
  s.landmark_w = ca.p_w_c + ca.r_w_c * Eigen::Vector3d(0.3 * u(rng), 0.3 * u(rng), 1.0) * depth;
  s.p_j = s.p_a + Eigen::Vector3d(1.5 * u(rng), 1.5 * u(rng), 1.5 * u(rng));
  s.r_j = random_rotation(rng, 0.3) * s.r_a;
  return s;
}

TEST(ReprojectionFactor,
     GivenRandomPosesExtrinsicsDepthAndOffsetThenJacobiansMatchCentralDifferences) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    const Scene s = random_scene(rng, Eigen::Vector3d::Zero());
    const CameraPose ca = camera_pose(s.p_a, s.r_a, s.p_bc, s.r_bc);
    const CameraPose cj = camera_pose(s.p_j, s.r_j, s.p_bc, s.r_bc);
    const Eigen::Vector3d in_a = ca.r_w_c.transpose() * (s.landmark_w - ca.p_w_c);
    // Observations off the truth by a few pixels, moving features, an offset
    // of a few ms away from td0: every term of the model is exercised.
    FeatureTrack anchor{project(ca, s.landmark_w), Eigen::Vector2d(0.3 * u(rng), 0.3 * u(rng))};
    FeatureTrack seen{project(cj, s.landmark_w) + Eigen::Vector2d(0.01 * u(rng), 0.01 * u(rng)),
                      Eigen::Vector2d(0.3 * u(rng), 0.3 * u(rng))};
    ReprojectionFactor factor;
    const double td0 = 0.01 * u(rng);
    ASSERT_TRUE(factor.set(anchor, seen, td0, kFocalPx, 1.5).ok());
    Blocks b = blocks_of(s, (1.0 + 0.1 * u(rng)) / in_a.z(), td0 + 0.005 * u(rng));
    using V = std::vector<double>;
    const std::vector<graph::testing::TestBlock> blocks = {
        {BlockKind::kVector, V(b.p_a.begin(), b.p_a.end())},
        {BlockKind::kQuaternion, V(b.q_a.begin(), b.q_a.end())},
        {BlockKind::kVector, V(b.p_j.begin(), b.p_j.end())},
        {BlockKind::kQuaternion, V(b.q_j.begin(), b.q_j.end())},
        {BlockKind::kVector, V(b.p_bc.begin(), b.p_bc.end())},
        {BlockKind::kQuaternion, V(b.q_bc.begin(), b.q_bc.end())},
        {BlockKind::kVector, V{b.rho}},
        {BlockKind::kVector, V{b.td}}};
    const auto check = graph::testing::check_jacobians(factor, blocks, 1e-6);
    // Steps of 1e-6 around coordinates of metres: the central difference's
    // truncation (h^2/6 r''') is below 1e-9 of the entries and its rounding
    // (eps |r| / h, |r| up to ~50) about 1e-8 absolute, so 1e-6 of each
    // block's largest entry is met by a right Jacobian with margin, while a
    // missing term or a wrong sign is of the order of the entries.
    for (std::size_t k = 0; k < blocks.size(); ++k) {
      EXPECT_GT(check.block_value[k], 0.0) << "trial " << trial << " block " << k;
      EXPECT_LT(check.block_error[k], 1e-6 * check.block_value[k])
          << "trial " << trial << " block " << k << ": " << check.block_error[k] << " of "
          << check.block_value[k];
    }
  }
}

TEST(ReprojectionFactor, GivenAConsistentConfigurationInEcefThenTheResidualIsZero) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const Eigen::Vector3d tokyo = geodetic_to_ecef(Geodetic{35.3 * kDegToRad, 139.5 * kDegToRad, 60});
  for (int trial = 0; trial < 20; ++trial) {
    const Scene s = random_scene(rng, tokyo);
    const CameraPose ca = camera_pose(s.p_a, s.r_a, s.p_bc, s.r_bc);
    const CameraPose cj = camera_pose(s.p_j, s.r_j, s.p_bc, s.r_bc);
    const double depth = (ca.r_w_c.transpose() * (s.landmark_w - ca.p_w_c)).z();
    // The true offset is 6 ms past td0: both observations were made where the
    // features were 6 ms of their motion earlier.
    const double td0 = 0.002, td = 0.008;
    const Eigen::Vector2d va(0.2 * u(rng), 0.2 * u(rng)), vj(0.2 * u(rng), 0.2 * u(rng));
    ReprojectionFactor factor;
    ASSERT_TRUE(factor
                    .set({project(ca, s.landmark_w) - va * (td - td0), va},
                         {project(cj, s.landmark_w) - vj * (td - td0), vj}, td0, kFocalPx, 1.0)
                    .ok());
    Blocks b = blocks_of(s, 1.0 / depth, td);
    auto ptr = b.pointers();
    Eigen::Vector2d r;
    ASSERT_TRUE(factor.Evaluate(ptr.data(), r.data(), nullptr));
    // ECEF coordinates round at ~1e-9 m: 1e-10 rad at 10 m, 5e-8 px.
    EXPECT_LT(r.norm(), 1e-6) << "trial " << trial;
    // A depth 10 % off moves the point by metres: pixels of residual.
    b.rho *= 1.1;
    ASSERT_TRUE(factor.Evaluate(ptr.data(), r.data(), nullptr));
    EXPECT_GT(r.norm(), 0.05) << "trial " << trial;
  }
}

TEST(ReprojectionFactor, GivenBadInputThenSetRefusesAndEvaluateFailsBehindEitherCamera) {
  ReprojectionFactor factor;
  EXPECT_EQ(factor.set({}, {}, 0.0, kFocalPx, 0.0).error().code(), Errc::kInvalidArgument);
  EXPECT_EQ(factor.set({}, {Eigen::Vector2d(NAN, 0.0), {}}, 0.0, kFocalPx, 1.0).error().code(),
            Errc::kInvalidArgument);
  ASSERT_TRUE(factor.set({}, {}, 0.0, kFocalPx, 1.0).ok());
  // Anchor and observer at the same place, camera = body: the landmark on the
  // optical axis is 10 m in front; rho <= 0 or an observer 20 m ahead (the
  // point then behind it) is not a valid state.
  Scene s{Eigen::Vector3d::Zero(),     Eigen::Vector3d::Zero(),     Eigen::Vector3d::Zero(),
          Eigen::Matrix3d::Identity(), Eigen::Matrix3d::Identity(), Eigen::Matrix3d::Identity(),
          Eigen::Vector3d::Zero()};
  Blocks b = blocks_of(s, 0.1, 0.0);
  auto ptr = b.pointers();
  Eigen::Vector2d r;
  EXPECT_TRUE(factor.Evaluate(ptr.data(), r.data(), nullptr));
  EXPECT_LT(r.norm(), 1e-12);
  b.rho = -0.01;
  EXPECT_FALSE(factor.Evaluate(ptr.data(), r.data(), nullptr));
  b.rho = 0.1;
  b.p_j = {0.0, 0.0, 20.0};
  EXPECT_FALSE(factor.Evaluate(ptr.data(), r.data(), nullptr));
}

TEST(ReprojectionFactor, GivenALandmarkAtInfinityThenOnlyTheRotationsActAndJacobiansHoldNearIt) {
  std::mt19937 rng(31);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int trial = 0; trial < 10; ++trial) {
    const Scene s = random_scene(rng, Eigen::Vector3d::Zero());
    const CameraPose ca = camera_pose(s.p_a, s.r_a, s.p_bc, s.r_bc);
    const CameraPose cj = camera_pose(s.p_j, s.r_j, s.p_bc, s.r_bc);
    const Eigen::Vector2d xa = project(ca, s.landmark_w);
    // rho = 0: the direction R_c_j^T R_w_ca b, whatever the translations.
    const Eigen::Vector3d dir =
        cj.r_w_c.transpose() * ca.r_w_c * Eigen::Vector3d(xa.x(), xa.y(), 1);
    if (dir.z() <= 0.1)
      continue;
    ReprojectionFactor factor;
    ASSERT_TRUE(factor.set({xa, {}}, {dir.head<2>() / dir.z(), {}}, 0.0, kFocalPx, 1.0).ok());
    Blocks b = blocks_of(s, 0.0, 0.0);
    auto ptr = b.pointers();
    Eigen::Vector2d r;
    ASSERT_TRUE(factor.Evaluate(ptr.data(), r.data(), nullptr));
    EXPECT_LT(r.norm(), 1e-9) << "trial " << trial;
    // A kilometre away (rho 1e-3), steps of 1e-6 stay on the positive side.
    b.rho = 1e-3;
    using V = std::vector<double>;
    const auto check =
        graph::testing::check_jacobians(factor,
                                        {{BlockKind::kVector, V(b.p_a.begin(), b.p_a.end())},
                                         {BlockKind::kQuaternion, V(b.q_a.begin(), b.q_a.end())},
                                         {BlockKind::kVector, V(b.p_j.begin(), b.p_j.end())},
                                         {BlockKind::kQuaternion, V(b.q_j.begin(), b.q_j.end())},
                                         {BlockKind::kVector, V(b.p_bc.begin(), b.p_bc.end())},
                                         {BlockKind::kQuaternion, V(b.q_bc.begin(), b.q_bc.end())},
                                         {BlockKind::kVector, V{b.rho}},
                                         {BlockKind::kVector, V{b.td}}},
                                        1e-6);
    // The translations' blocks shrink with rho (1e-3 here) and td's is zero
    // (no feature velocity), so each block is held to 1e-6 of its largest
    // entry plus the central difference's rounding floor, eps f |proj| / h
    // = 2.2e-16 * 460 * ~1 / 2e-6 = 5e-8.
    for (std::size_t k = 0; k < check.block_error.size(); ++k)
      EXPECT_LT(check.block_error[k], 1e-6 * check.block_value[k] + 1e-7)
          << "trial " << trial << " block " << k;
  }
}

// Simulation of the camera's latency: a vehicle drives forward at 3 m/s
// while its heading and pitch oscillate (0.15 rad at 0.5 Hz, 0.05 rad at
// 0.37 Hz), so features sweep across the image at up to ~0.5 normalised
// units per second and change speed. Each image is exposed 8 ms before its
// stamp, and its keyframe state is placed at the stamp (td0 = 0). The camera
// runs at 30 Hz and every sixth image is a keyframe; a feature's image
// velocity is the backward difference with the image before, as the frontend
// gives it. Pixel noise 0.3 px (sigma), fixed seed.
//
// The rotation has to change its rate: under a constant-rate motion a delay
// shifts every frame alike and leaves the poses relative to the anchor --
// all that anchored landmarks see -- unchanged, so td would not be
// observable from vision with fixed poses.
struct LatencySimulation {
  static constexpr double kLatencyS = 0.008;
  static constexpr double kImageDtS = 1.0 / 30.0;
  static constexpr double kKeyframeDtS = 6 * kImageDtS;
  static constexpr int kKeyframes = 6;
  Eigen::Vector3d p_bc{0.05, 0.02, -0.03};
  Eigen::Matrix3d r_bc = forward_camera(Eigen::Matrix3d::Identity());

  Eigen::Vector3d body_position(double t) const {
    return {3.0 * t, 0.2 * std::sin(1.5 * t), 0.05 * t};
  }
  Eigen::Matrix3d body_rotation(double t) const {
    return (Eigen::AngleAxisd(0.15 * std::sin(kPi * t), Eigen::Vector3d::UnitZ()) *
            Eigen::AngleAxisd(0.05 * std::sin(2.3 * t), Eigen::Vector3d::UnitY()))
        .toRotationMatrix();
  }
  CameraPose camera(double t) const {
    return camera_pose(body_position(t), body_rotation(t), p_bc, r_bc);
  }
};

TEST(ReprojectionFactor,
     GivenAnEightMillisecondCameraLatencyWhenOnlyTdAndDepthsAreFreeThenTdIsRecoveredWithin1Ms) {
  const LatencySimulation sim;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> noise(0.0, 0.3 / kFocalPx);
  std::vector<Eigen::Vector3d> landmarks;
  for (int i = 0; i < 40; ++i)
    landmarks.emplace_back(20.0 + 10.0 * u(rng), 6.0 * u(rng), 2.5 * u(rng));
  // Keyframe k's observation (images stamped at t_k) and the image before.
  std::vector<std::vector<FeatureTrack>> tracks(LatencySimulation::kKeyframes);
  for (int k = 0; k < LatencySimulation::kKeyframes; ++k) {
    const double exposure = k * LatencySimulation::kKeyframeDtS - LatencySimulation::kLatencyS;
    for (const auto& l : landmarks) {
      const Eigen::Vector2d now =
          project(sim.camera(exposure), l) + Eigen::Vector2d(noise(rng), noise(rng));
      const Eigen::Vector2d before =
          project(sim.camera(exposure - LatencySimulation::kImageDtS), l) +
          Eigen::Vector2d(noise(rng), noise(rng));
      tracks[static_cast<std::size_t>(k)].push_back(
          {now, (now - before) / LatencySimulation::kImageDtS});
    }
  }
  auto track = [&](int k, std::size_t l) { return tracks[static_cast<std::size_t>(k)][l]; };

  // The keyframe states (truth at the stamps) and the extrinsics, held fixed.
  std::vector<std::array<double, 3>> p(LatencySimulation::kKeyframes);
  std::vector<std::array<double, 4>> q(LatencySimulation::kKeyframes);
  for (int k = 0; k < LatencySimulation::kKeyframes; ++k) {
    p[static_cast<std::size_t>(k)] = packed(sim.body_position(k * LatencySimulation::kKeyframeDtS));
    q[static_cast<std::size_t>(k)] = packed(sim.body_rotation(k * LatencySimulation::kKeyframeDtS));
  }
  std::array<double, 3> p_bc = packed(sim.p_bc);
  std::array<double, 4> q_bc = packed(sim.r_bc);
  const CameraPose anchor_camera = sim.camera(0.0);
  std::vector<double> rho(landmarks.size());
  for (std::size_t l = 0; l < landmarks.size(); ++l) {
    const auto truth = anchor_inverse_depth(landmarks[l], anchor_camera, 0.1);
    ASSERT_TRUE(truth.ok());
    rho[l] = *truth * (1.0 + 0.1 * u(rng));  // depths 10 % off to start
  }

  auto solve = [&](bool td_free, double* td, double* final_cost) {
    ceres::Problem::Options options;
    options.manifold_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    options.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    ceres::Problem problem(options);
    ceres::QuaternionManifold quaternion;
    std::vector<std::unique_ptr<ReprojectionFactor>> factors;
    for (std::size_t l = 0; l < landmarks.size(); ++l) {
      for (int k = 1; k < LatencySimulation::kKeyframes; ++k) {
        auto f = std::make_unique<ReprojectionFactor>();
        ASSERT_TRUE(f->set(track(0, l), track(k, l), 0.0, kFocalPx, 0.3).ok());
        problem.AddResidualBlock(
            f.get(), nullptr, p[0].data(), q[0].data(), p[static_cast<std::size_t>(k)].data(),
            q[static_cast<std::size_t>(k)].data(), p_bc.data(), q_bc.data(), &rho[l], td);
        factors.push_back(std::move(f));
      }
    }
    for (int k = 0; k < LatencySimulation::kKeyframes; ++k) {
      problem.SetManifold(q[static_cast<std::size_t>(k)].data(), &quaternion);
      problem.SetParameterBlockConstant(p[static_cast<std::size_t>(k)].data());
      problem.SetParameterBlockConstant(q[static_cast<std::size_t>(k)].data());
    }
    problem.SetManifold(q_bc.data(), &quaternion);
    problem.SetParameterBlockConstant(p_bc.data());
    problem.SetParameterBlockConstant(q_bc.data());
    if (!td_free)
      problem.SetParameterBlockConstant(td);
    ceres::Solver::Options solver;
    solver.max_num_iterations = 50;
    solver.linear_solver_type = ceres::DENSE_SCHUR;
    ceres::Solver::Summary summary;
    ceres::Solve(solver, &problem, &summary);
    ASSERT_TRUE(summary.IsSolutionUsable()) << summary.BriefReport();
    *final_cost = summary.final_cost;
  };

  double td_fixed = 0.0, cost_fixed = 0.0;
  solve(false, &td_fixed, &cost_fixed);
  double td = 0.0, cost = 0.0;
  solve(true, &td, &cost);
  EXPECT_NEAR(td, LatencySimulation::kLatencyS, 1e-3) << td;
  // Measured: td 8.34 ms (8.18 ms without the pixel noise: the backward
  // difference lags the feature's velocity by half an image interval).
  // Holding td at 0 leaves the 8 ms of feature motion (up to ~2 px) in the
  // residuals: the cost is 6 times the fitted one (3312 vs 541).
  EXPECT_GT(cost_fixed, 4.0 * cost) << cost_fixed << " vs " << cost;
}

// Cameras near Tokyo in ECEF, 1.2 m apart, looking at a point 15 m away.
struct TriangulationScene {
  std::vector<CameraPose> cameras;
  std::vector<Eigen::Vector2d> xy;
  Eigen::Vector3d point;
};

TriangulationScene ecef_scene(std::mt19937& rng, int n) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  TriangulationScene s;
  const Eigen::Vector3d origin =
      geodetic_to_ecef(Geodetic{35.3 * kDegToRad, 139.5 * kDegToRad, 60});
  const Eigen::Matrix3d r0 = random_rotation(rng, 3.0);
  s.point = origin + r0 * Eigen::Vector3d(0.2 * u(rng), 0.2 * u(rng), 15.0);
  for (int i = 0; i < n; ++i) {
    // Spread sideways 1.2 m apart (parallax ~4.6 deg at 15 m), plus jitter.
    const double side = 1.2 * (i - 0.5 * (n - 1));
    CameraPose c{random_rotation(rng, 0.05) * r0,
                 origin + r0 * Eigen::Vector3d(side + 0.2 * u(rng), 0.3 * u(rng), 0.3 * u(rng))};
    s.cameras.push_back(c);
    s.xy.push_back(project(c, s.point));
  }
  return s;
}

TEST(Triangulation, GivenExactObservationsThenThePointIsRecoveredTo1e6Metres) {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 20; ++trial) {
    const TriangulationScene s = ecef_scene(rng, 2 + trial % 4);
    for (int iterations : {0, 5}) {
      TriangulationConfig config;
      config.refine_iterations = iterations;
      const auto t = triangulate(s.cameras, s.xy, config);
      ASSERT_TRUE(t.ok()) << t.error().message();
      EXPECT_LT((t->p_w - s.point).norm(), 1e-6)
          << "trial " << trial << " iterations " << iterations;
      EXPECT_LT(t->rms_error_normalised, 1e-9);
      EXPECT_GT(t->parallax_rad, config.min_parallax_rad);
      const auto rho = anchor_inverse_depth(t->p_w, s.cameras[0], config.min_depth_m);
      ASSERT_TRUE(rho.ok());
      const double depth = s.cameras[0].r_w_c.col(2).dot(s.point - s.cameras[0].p_w_c);
      EXPECT_NEAR(*rho, 1.0 / depth, 1e-9);
    }
  }
}

TEST(Triangulation, GivenNoisyObservationsThenRefinementReducesTheError) {
  // 0.5 px noise (at 460 px) on 4 views: Gauss-Newton minimises the
  // reprojection error, which the algebraic DLT solution does not.
  std::mt19937 rng(9);
  std::normal_distribution<double> noise(0.0, 0.5 / kFocalPx);
  TriangulationScene s = ecef_scene(rng, 4);
  for (auto& z : s.xy)
    z += Eigen::Vector2d(noise(rng), noise(rng));
  TriangulationConfig linear;
  linear.refine_iterations = 0;
  const auto a = triangulate(s.cameras, s.xy, linear);
  const auto b = triangulate(s.cameras, s.xy, TriangulationConfig{});
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_LE(b->rms_error_normalised, a->rms_error_normalised);
  EXPECT_LT(b->rms_error_normalised, 2.0 / kFocalPx);
}

TEST(Triangulation, GivenAPureRotationThenItIsRefusedForParallax) {
  std::mt19937 rng(13);
  TriangulationScene s = ecef_scene(rng, 2);
  s.cameras[1].p_w_c = s.cameras[0].p_w_c;
  s.cameras[1].r_w_c = random_rotation(rng, 0.1) * s.cameras[0].r_w_c;
  s.xy[1] = project(s.cameras[1], s.point);
  const auto t = triangulate(s.cameras, s.xy, TriangulationConfig{});
  ASSERT_FALSE(t.ok());
  EXPECT_EQ(t.error().code(), Errc::kOutOfRange);
  EXPECT_NE(t.error().message().find("parallax"), std::string_view::npos) << t.error().message();
}

TEST(Triangulation, GivenNoMotionThenItIsRefusedWithoutNan) {
  // Identical poses and identical observations; then identical poses with
  // observations that disagree (rays crossing only at the camera centre).
  std::mt19937 rng(17);
  TriangulationScene s = ecef_scene(rng, 2);
  s.cameras[1] = s.cameras[0];
  s.xy[1] = s.xy[0];
  const auto same = triangulate(s.cameras, s.xy, TriangulationConfig{});
  ASSERT_FALSE(same.ok());
  EXPECT_EQ(same.error().code(), Errc::kOutOfRange);
  s.xy[1] = s.xy[0] + Eigen::Vector2d(0.05, -0.03);
  const auto crossing = triangulate(s.cameras, s.xy, TriangulationConfig{});
  ASSERT_FALSE(crossing.ok());
  EXPECT_EQ(crossing.error().code(), Errc::kOutOfRange) << crossing.error().message();
}

TEST(Triangulation, GivenAPointBehindACameraThenItIsRefused) {
  // Camera 1 stands 5 m beyond the point and 2 m aside, looking the same way
  // as camera 0: the point is behind it (its projection still has finite
  // coordinates).
  std::mt19937 rng(19);
  TriangulationScene s = ecef_scene(rng, 2);
  const Eigen::Matrix3d r = s.cameras[0].r_w_c;
  s.cameras[1].r_w_c = r;
  s.cameras[1].p_w_c = s.point + r * Eigen::Vector3d(2.0, 0.0, 5.0);
  s.xy[1] = project(s.cameras[1], s.point);
  const auto t = triangulate(s.cameras, s.xy, TriangulationConfig{});
  ASSERT_FALSE(t.ok());
  EXPECT_EQ(t.error().code(), Errc::kOutOfRange);
  EXPECT_NE(t.error().message().find("camera 1"), std::string_view::npos) << t.error().message();
}

TEST(Triangulation, GivenTooFewOrNonFiniteObservationsThenInvalidArgument) {
  std::mt19937 rng(23);
  TriangulationScene s = ecef_scene(rng, 2);
  EXPECT_EQ(
      triangulate(std::span(s.cameras).first(1), std::span(s.xy).first(1), TriangulationConfig{})
          .error()
          .code(),
      Errc::kInvalidArgument);
  s.xy[1].x() = NAN;
  EXPECT_EQ(triangulate(s.cameras, s.xy, TriangulationConfig{}).error().code(),
            Errc::kInvalidArgument);
}

TEST(VisualFactors, GivenArmedStorageWhenSetEvaluateAndTriangulateThenNothingAllocates) {
  std::mt19937 rng(29);
  const Scene s = random_scene(rng, Eigen::Vector3d::Zero());
  const TriangulationScene t = ecef_scene(rng, 3);
  ReprojectionFactor factor;
  Blocks b = blocks_of(s, 0.05, 0.001);
  auto ptr = b.pointers();
  Eigen::Vector2d r;
  std::array<double, 2 * 4> j4{};
  std::array<double, 2 * 3> j3{};
  std::array<double, 2> j1{};
  std::array<double*, 8> jac = {j3.data(), j4.data(), j3.data(), j4.data(),
                                j3.data(), j4.data(), j1.data(), j1.data()};
  alloc::Mark mark;
  const Status armed =
      factor.set({Eigen::Vector2d(0.01, 0.02), Eigen::Vector2d(0.1, 0.0)},
                 {Eigen::Vector2d(-0.02, 0.03), Eigen::Vector2d(0.2, 0.1)}, 0.0, kFocalPx, 1.0);
  const bool evaluated = factor.Evaluate(ptr.data(), r.data(), jac.data());
  const auto point = triangulate(t.cameras, t.xy, TriangulationConfig{});
  const auto refused = triangulate(std::span(t.cameras).first(1), std::span(t.xy).first(1),
                                   TriangulationConfig{});  // an error path
  EXPECT_EQ(mark.thread_allocations(), 0U);
  EXPECT_TRUE(armed.ok());
  EXPECT_TRUE(evaluated);
  EXPECT_TRUE(point.ok());
  EXPECT_FALSE(refused.ok());
}

}  // namespace
}  // namespace gici::vision
