#include "gici/fw/landmark_scene.hpp"

#include <algorithm>
#include <filesystem>

namespace gici::fw {

bool LandmarkScene::present(const std::string& dir) {
  std::error_code ec;
  const std::filesystem::path d(dir);
  return std::filesystem::exists(d / "landmarks.csv", ec);
}

Result<std::shared_ptr<LandmarkScene>> LandmarkScene::load(const std::string& dir,
                                                           std::int64_t board_minus_gps_ns) {
  const std::filesystem::path d(dir);
  const std::string scenario_path = (d / "scenario.yaml").string();
  auto config = scenario::load_scenario_yaml(scenario_path);
  if (!config.ok())
    return config.error().with_context("camera scene");
  GICI_RETURN_IF_ERROR(config->camera.intrinsics.validate());
  auto trajectory = scenario::Trajectory::create(config->trajectory);
  if (!trajectory.ok())
    return trajectory.error().with_context(fmt::format("camera scene: {}", scenario_path));
  const std::string landmarks_path = (d / "landmarks.csv").string();
  auto landmarks = scenario::read_landmarks_csv(landmarks_path);
  if (!landmarks.ok())
    return landmarks.error().with_context("camera scene");
  std::shared_ptr<LandmarkScene> s(new LandmarkScene(std::move(*config), std::move(*trajectory)));
  s->landmarks_ = std::move(*landmarks);
  s->render_.min_depth_m = s->config_.camera.min_depth_m;
  s->render_.max_depth_m = s->config_.camera.max_depth_m;
  s->visible_.reserve(s->landmarks_.size());
  s->board_minus_gps_ns_ = board_minus_gps_ns;
  s->source_ = landmarks_path;
  return s;
}

void LandmarkScene::render(std::int64_t exposure_mid_ns, std::span<std::uint8_t> image,
                           std::uint32_t width, std::uint32_t height,
                           std::uint32_t stride_bytes) noexcept {
  const vision::PinholeRadtan& camera = config_.camera.intrinsics;
  if (width != camera.width_px || height != camera.height_px) {
    refused_.fetch_add(1, std::memory_order_relaxed);
    for (std::uint32_t y = 0; y < height; ++y)
      std::fill_n(image.data() + static_cast<std::size_t>(y) * stride_bytes, width,
                  render_.background);
    return;
  }
  const std::int64_t gps_ns = exposure_mid_ns - board_minus_gps_ns_;
  const double t_s = static_cast<double>(gps_ns - config_.start.ns()) * 1e-9 + config_.camera.td_s;
  const scenario::TruthState body = trajectory_.at(t_s);
  if (!scenario::render_landmarks(camera, config_.camera.mount, render_, landmarks_, body, image,
                                  stride_bytes, &visible_)
           .ok()) {
    refused_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  rendered_.fetch_add(1, std::memory_order_relaxed);
  if (visible_.size() > max_visible_.load(std::memory_order_relaxed))
    max_visible_.store(visible_.size(), std::memory_order_relaxed);
}

}  // namespace gici::fw
