#include "gici/scenario/landmarks.hpp"

#include <algorithm>
#include <cmath>

#include "gici/core/geodesy.hpp"
#include "gici/scenario/random.hpp"

namespace gici::scenario {

Result<std::vector<Landmark>> make_landmark_field(const Trajectory& trajectory,
                                                  const LandmarkFieldConfig& config) {
  if (!(config.spacing_m > 0.0) || !(config.min_offset_m > 0.0) ||
      !(config.max_offset_m >= config.min_offset_m) ||
      !(config.max_height_m >= config.min_height_m))
    return make_error(Errc::kInvalidArgument,
                      "landmarks: spacing and offsets must be positive, offsets and heights "
                      "in order (min <= max)");
  Rng rng(config.seed, "landmarks");
  std::vector<Landmark> out;
  std::uint32_t next_id = 1;
  double travelled = 0.0;
  double next_at = 0.0;
  TruthState prev = trajectory.grid(0);
  for (std::size_t k = 1; k < trajectory.grid_size(); ++k) {
    const TruthState s = trajectory.grid(k);
    travelled += (s.p_ecef_m - prev.p_ecef_m).norm();
    prev = s;
    if (travelled < next_at)
      continue;
    next_at = travelled + config.spacing_m;
    // Local frame at the state: right of the heading (horizontal), up.
    const Eigen::Matrix3d r_en = rotation_ecef_to_enu(s.llh).transpose();  // ENU -> ECEF
    const double yaw = s.yaw_rad;                                          // from north, clockwise
    const Eigen::Vector3d right_enu(std::cos(yaw), -std::sin(yaw), 0.0);
    for (int side = -1; side <= 1; side += 2) {
      const double offset =
          config.min_offset_m + (config.max_offset_m - config.min_offset_m) * rng.uniform();
      const double height =
          config.min_height_m + (config.max_height_m - config.min_height_m) * rng.uniform();
      const Eigen::Vector3d d_enu = side * offset * right_enu + Eigen::Vector3d(0, 0, height);
      out.push_back(Landmark{next_id++, s.p_ecef_m + r_en * d_enu});
    }
  }
  return out;
}

namespace {

// Length of [a0, a1] inside [b0, b1].
double overlap(double a0, double a1, double b0, double b1) {
  return std::max(0.0, std::min(a1, b1) - std::max(a0, b0));
}

void draw_corner(const RenderConfig& c, const VisibleLandmark& v, std::uint32_t width,
                 std::uint32_t height, std::span<std::uint8_t> image, std::uint32_t stride) {
  // Each landmark its own contrast and parity (from its id), as real
  // corners differ: identical patterns side by side would let the tracker
  // slip from one to the next.
  std::uint32_t hash = v.id * 2654435761u;
  hash ^= hash >> 15;
  const double spread = static_cast<double>(hash % 1000) / 999.0;  // 0..1
  const double hi = c.bright - 0.45 * (c.bright - c.background) * spread;
  const double lo = c.dark + 0.45 * (c.background - c.dark) * (1.0 - spread);
  const bool swap = ((hash >> 10) & 1u) != 0;
  const double first = swap ? lo : hi;   // upper-left and lower-right
  const double second = swap ? hi : lo;  // upper-right and lower-left
  const double u = v.pixel.x();
  const double w = v.pixel.y();
  const double h = v.half_px;
  const int x0 = std::max(0, static_cast<int>(std::floor(u - h)));
  const int x1 = std::min(static_cast<int>(width) - 1, static_cast<int>(std::ceil(u + h)));
  const int y0 = std::max(0, static_cast<int>(std::floor(w - h)));
  const int y1 = std::min(static_cast<int>(height) - 1, static_cast<int>(std::ceil(w + h)));
  for (int y = y0; y <= y1; ++y) {
    const double up = overlap(y - 0.5, y + 0.5, w - h, w);
    const double down = overlap(y - 0.5, y + 0.5, w, w + h);
    if (up + down <= 0.0)
      continue;
    std::uint8_t* row = image.data() + static_cast<std::size_t>(y) * stride;
    for (int x = x0; x <= x1; ++x) {
      const double left = overlap(x - 0.5, x + 0.5, u - h, u);
      const double right = overlap(x - 0.5, x + 0.5, u, u + h);
      const double covered = (left + right) * (up + down);
      if (covered <= 0.0)
        continue;
      const double a = left * up + right * down;
      const double b = right * up + left * down;
      const double value = row[x] * (1.0 - covered) + first * a + second * b;
      row[x] = static_cast<std::uint8_t>(std::clamp(std::lround(value), 0L, 255L));
    }
  }
}

}  // namespace

Status render_landmarks(const vision::PinholeRadtan& camera, const CameraMount& mount,
                        const RenderConfig& config, std::span<const Landmark> landmarks,
                        const TruthState& body, std::span<std::uint8_t> image,
                        std::uint32_t stride_bytes, std::vector<VisibleLandmark>* visible) {
  if (stride_bytes < camera.width_px ||
      image.size() < static_cast<std::size_t>(stride_bytes) * camera.height_px)
    return make_error(Errc::kInvalidArgument,
                      "landmarks: an image of {} bytes (stride {}) for a {}x{} camera",
                      image.size(), stride_bytes, camera.width_px, camera.height_px);
  for (std::uint32_t y = 0; y < camera.height_px; ++y)
    std::fill_n(image.data() + static_cast<std::size_t>(y) * stride_bytes, camera.width_px,
                config.background);
  std::vector<VisibleLandmark> local;
  std::vector<VisibleLandmark>& seen = visible != nullptr ? *visible : local;
  seen.clear();
  // Camera pose: R_ec = R_eb R_bc, origin p_e + R_eb p_bc.
  const Eigen::Matrix3d r_ec = body.r_eb * mount.r_bc;
  const Eigen::Vector3d p_ec = body.p_ecef_m + body.r_eb * mount.p_bc_m;
  for (const Landmark& l : landmarks) {
    const Eigen::Vector3d p_c = r_ec.transpose() * (l.p_ecef_m - p_ec);
    if (p_c.z() < config.min_depth_m || p_c.z() > config.max_depth_m)
      continue;
    // Outside a generous cone: the distortion model is only meant for the
    // field of view.
    if (std::abs(p_c.x()) > 1.5 * p_c.z() || std::abs(p_c.y()) > 1.5 * p_c.z())
      continue;
    const Eigen::Vector2d px = camera.project(p_c);
    const double half = std::clamp(camera.fx * config.corner_size_m / p_c.z(), config.min_half_px,
                                   config.max_half_px);
    if (px.x() < -half || px.y() < -half || px.x() > camera.width_px - 1.0 + half ||
        px.y() > camera.height_px - 1.0 + half)
      continue;
    seen.push_back(VisibleLandmark{l.id, px, p_c.z(), half});
  }
  std::sort(seen.begin(), seen.end(), [](const VisibleLandmark& a, const VisibleLandmark& b) {
    return a.depth_m > b.depth_m || (a.depth_m == b.depth_m && a.id < b.id);
  });
  for (const VisibleLandmark& v : seen)
    draw_corner(config, v, camera.width_px, camera.height_px, image, stride_bytes);
  return Status::success();
}

void observe_landmarks(const vision::PinholeRadtan& camera, const CameraMount& mount,
                       const RenderConfig& config, std::span<const Landmark> landmarks,
                       const TruthState& body, std::vector<VisibleLandmark>& seen) {
  seen.clear();
  const Eigen::Matrix3d r_ec = body.r_eb * mount.r_bc;
  const Eigen::Vector3d p_ec = body.p_ecef_m + body.r_eb * mount.p_bc_m;
  for (const Landmark& l : landmarks) {
    const Eigen::Vector3d p_c = r_ec.transpose() * (l.p_ecef_m - p_ec);
    if (p_c.z() < config.min_depth_m || p_c.z() > config.max_depth_m)
      continue;
    if (std::abs(p_c.x()) > 1.5 * p_c.z() || std::abs(p_c.y()) > 1.5 * p_c.z())
      continue;
    const Eigen::Vector2d px = camera.project(p_c);
    if (camera.inside(px))
      seen.push_back(VisibleLandmark{l.id, px, p_c.z(), 0.0});
  }
}

}  // namespace gici::scenario
