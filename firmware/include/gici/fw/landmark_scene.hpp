// The scene of a simulated folder (gici-sim --landmarks): what the simulated
// MT9V034 sees in gici-fw's replay instead of its test pattern.
//
// The folder's landmarks.csv is the field; the truth trajectory is the one
// gici-sim drove, made again from the folder's scenario.yaml (the same
// Trajectory::create on the same configuration gives the same states that
// truth.csv lists); the camera is scenario.yaml's camera (intrinsics, mount,
// td_s, depth range). A frame exposed around board time t shows the view
// from the truth pose at GPS time t - offset + td_s (the true exposure of a
// frame stamped t), drawn by render_landmarks (host/sim/scenario).
//
// Everything is sized in load(): a frame renders without allocating.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "gici/core/result.hpp"
#include "gici/core/time.hpp"
#include "gici/scenario/landmarks.hpp"
#include "gici/scenario/scenario.hpp"
#include "gici/sim/sim_mt9v034.hpp"

namespace gici::fw {

class LandmarkScene final : public sim::SceneImageSource {
 public:
  // `dir`: the folder (landmarks.csv, scenario.yaml). `board_minus_gps_ns`:
  // board time minus GPS time of the replay. Errors name the file.
  static Result<std::shared_ptr<LandmarkScene>> load(const std::string& dir,
                                                     std::int64_t board_minus_gps_ns);
  // True when `dir` holds a landmark field (landmarks.csv); load() then
  // needs scenario.yaml next to it (its error names the missing file).
  static bool present(const std::string& dir);

  void render(std::int64_t exposure_mid_ns, std::span<std::uint8_t> image, std::uint32_t width,
              std::uint32_t height, std::uint32_t stride_bytes) noexcept override;

  [[nodiscard]] const scenario::CameraSceneConfig& camera() const noexcept {
    return config_.camera;
  }
  [[nodiscard]] std::size_t landmarks() const noexcept { return landmarks_.size(); }
  // Frames rendered, and those the renderer refused (wrong image size: grey).
  [[nodiscard]] std::uint64_t rendered() const noexcept {
    return rendered_.load(std::memory_order_relaxed);
  }
  [[nodiscard]] std::uint64_t refused() const noexcept {
    return refused_.load(std::memory_order_relaxed);
  }
  [[nodiscard]] std::size_t max_visible() const noexcept {
    return max_visible_.load(std::memory_order_relaxed);
  }
  [[nodiscard]] const std::string& source() const noexcept { return source_; }

 private:
  LandmarkScene(scenario::ScenarioConfig config, scenario::Trajectory trajectory)
      : config_(std::move(config)), trajectory_(std::move(trajectory)) {}

  scenario::ScenarioConfig config_;
  scenario::Trajectory trajectory_;
  std::vector<scenario::Landmark> landmarks_;
  scenario::RenderConfig render_;
  std::vector<scenario::VisibleLandmark> visible_;  // sized for every landmark
  std::int64_t board_minus_gps_ns_ = 0;
  // Written by the camera thread (in the sensor model's feed), read by the report.
  std::atomic<std::uint64_t> rendered_{0};
  std::atomic<std::uint64_t> refused_{0};
  std::atomic<std::size_t> max_visible_{0};
  std::string source_;
};

}  // namespace gici::fw
