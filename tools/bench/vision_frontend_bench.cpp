// Visual frontend cost per 752x480 frame (estimator/vision frontend.hpp) on
// real imagery of Debian's opencv-doc package, scaled to 752 px across and
// cropped to 752x480 grey, the MT9V034's format: Megamind.avi (270 frames of
// 720x528 at 24 Hz, camera moving within shots, cuts between them, dark
// scenes) and tree.avi (68 frames of 320x240 at 15 Hz, hand-held, leaves:
// texture everywhere, so the frontend keeps its 150 features). Default configuration: 150 features,
// 8x5 grid, KLT 21 px over 3 pyramid levels with the backward check, homography / fundamental
// RANSAC. The frames are decoded once, outside the timed loop; each frame's track() is timed on its
// own (steady clock) and the median and the 99th percentile over all timed frames are reported as
// counters (ms), with the mean features per frame and the RANSAC inlier ratio.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <string>
#include <vector>

#include "gici/estimator/vision/frontend.hpp"

namespace {

using namespace gici::vision;

const char* const kClips[] = {"/usr/share/doc/opencv-doc/examples/data/Megamind.avi",
                              "/usr/share/doc/opencv-doc/examples/data/tree.avi"};

std::vector<cv::Mat> load(const char* clip) {
  std::vector<cv::Mat> v;
  cv::VideoCapture video(clip);
  cv::Mat frame, grey, scaled;
  while (video.isOpened() && video.read(frame)) {
    cv::cvtColor(frame, grey, cv::COLOR_BGR2GRAY);
    const int h = grey.rows * 752 / grey.cols;
    cv::resize(grey, scaled, cv::Size(752, h), 0, 0, cv::INTER_AREA);
    v.push_back(scaled(cv::Rect(0, (h - 480) / 2, 752, 480)).clone());
  }
  return v;
}

const std::vector<cv::Mat>& frames(int clip) {
  static const std::vector<cv::Mat> out[2] = {load(kClips[0]), load(kClips[1])};
  return out[clip];
}

void BM_FrontendFrame752x480(benchmark::State& state) {
  const int clip = static_cast<int>(state.range(0));
  if (!std::filesystem::exists(kClips[clip]) || frames(clip).empty()) {
    state.SkipWithError("the opencv-doc clip is absent (tools/install-deps)");
    return;
  }
  FrontendConfig config;
  config.backward_check = state.range(1) != 0;
  auto fe = VisualFrontend::create(PinholeRadtan{}, config);
  if (!fe.ok()) {
    state.SkipWithError(fe.error().message().data());
    return;
  }
  std::vector<double> ms;
  ms.reserve(1 << 20);
  double features = 0.0;
  std::size_t i = 0;
  double t = 0.0;
  for (auto _ : state) {
    const cv::Mat& m = frames(clip)[i++ % frames(clip).size()];
    const ImageView image{m.data, 752, 480, static_cast<std::uint32_t>(m.step[0])};
    const auto start = std::chrono::steady_clock::now();
    auto f = (*fe)->track(image, t, FrameMotion{});
    const auto end = std::chrono::steady_clock::now();
    t += 0.05;
    benchmark::DoNotOptimize(f);
    ms.push_back(std::chrono::duration<double, std::milli>(end - start).count());
    features += f.ok() ? f->num_features : 0;
  }
  std::sort(ms.begin(), ms.end());
  state.counters["median_ms"] = ms[ms.size() / 2];
  state.counters["p99_ms"] = ms[std::min(ms.size() - 1, ms.size() * 99 / 100)];
  state.counters["features"] = features / static_cast<double>(ms.size());
  state.counters["inlier_ratio"] = (*fe)->totals().inlier_ratio();
  state.SetLabel(std::string(clip == 0 ? "Megamind" : "tree") + ", backward check " +
                 (config.backward_check ? "on" : "off"));
}
BENCHMARK(BM_FrontendFrame752x480)
    ->Args({0, 1})
    ->Args({0, 0})
    ->Args({1, 1})
    ->Args({1, 0})
    ->Unit(benchmark::kMillisecond);

}  // namespace
