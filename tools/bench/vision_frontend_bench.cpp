// Visual frontend cost per 752x480 frame (estimator/vision frontend.hpp) on
// real imagery: the Megamind.avi clip of Debian's opencv-doc package (270
// frames of 720x528 at 24 Hz, camera moving within shots, cuts between
// them), scaled to 752 px across and cropped to 752x480 grey, the MT9V034's
// format. Default configuration: 150 features, 8x5 grid, KLT 21 px over 3
// pyramid levels with the backward check, homography / fundamental RANSAC.
// The frames are decoded once, outside the timed loop; each frame's
// track() is timed on its own (steady clock) and the median and the 99th
// percentile over all timed frames are reported as counters (ms), with the
// mean features per frame and the RANSAC inlier ratio.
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

const char* const kClip = "/usr/share/doc/opencv-doc/examples/data/Megamind.avi";

const std::vector<cv::Mat>& frames() {
  static const std::vector<cv::Mat> out = [] {
    std::vector<cv::Mat> v;
    cv::VideoCapture video(kClip);
    cv::Mat frame, grey, scaled;
    while (video.isOpened() && video.read(frame)) {
      cv::cvtColor(frame, grey, cv::COLOR_BGR2GRAY);
      const int h = grey.rows * 752 / grey.cols;
      cv::resize(grey, scaled, cv::Size(752, h), 0, 0, cv::INTER_AREA);
      v.push_back(scaled(cv::Rect(0, (h - 480) / 2, 752, 480)).clone());
    }
    return v;
  }();
  return out;
}

void BM_FrontendFrame752x480(benchmark::State& state) {
  if (!std::filesystem::exists(kClip) || frames().empty()) {
    state.SkipWithError("Megamind.avi of opencv-doc is absent (tools/install-deps)");
    return;
  }
  FrontendConfig config;
  config.backward_check = state.range(0) != 0;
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
    const cv::Mat& m = frames()[i++ % frames().size()];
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
  state.SetLabel(std::to_string(frames().size()) + " Megamind frames, backward check " +
                 (config.backward_check ? "on" : "off"));
}
BENCHMARK(BM_FrontendFrame752x480)->Arg(1)->Arg(0)->Unit(benchmark::kMillisecond);

}  // namespace
