#include "gici/fw/camera_pipeline.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <utility>

#include "gici/core/constants.hpp"
#include "gici/core/logging.hpp"
#include "gici/hal/board.hpp"
#include "gici/sim/sim_backend.hpp"

namespace gici::fw {
namespace {

// The largest gyro bias taken from the navigation (rad/s; 5 deg/s, five
// times the BMI088's zero-rate offset bound): beyond it the estimate is wrong.
constexpr double kMaxGyroBiasRadS = 5.0 * kPi / 180.0;

// The camera thread's wait (board time): a stop request is seen at least this often.
constexpr std::int64_t kCameraWaitTimeoutNs = 200'000'000;

}  // namespace

CameraPipeline::~CameraPipeline() {
  stop();
  join();
}

Result<std::unique_ptr<CameraPipeline>> CameraPipeline::create(sim::SimBackend& backend,
                                                               sim::SimClock& clock,
                                                               Options options) {
  if (options.trigger_ns.empty())
    return make_error(Errc::kInvalidArgument, "camera: {}: no frames", options.source);
  std::unique_ptr<CameraPipeline> p(new CameraPipeline());
  mt9v034::Mt9v034Config config;
  config.mode = mt9v034::OperatingMode::kSnapshot;
  const double row_px = static_cast<double>(config.width_px + config.hblank_px);
  config.coarse_shutter_rows = static_cast<std::uint16_t>(
      std::lround(options.exposure_ms * 1e-3 * config.pixel_clock_hz / row_px));
  GICI_RETURN_IF_ERROR(mt9v034::validate(config));

  sim::SimMt9v034Config model_config;
  model_config.pattern_seed = options.pattern_seed;
  model_config.pixel_clock_hz = config.pixel_clock_hz;
  model_config.scene = options.scene;
  if (options.scene)
    options.camera_model = options.scene->camera().intrinsics;
  p->model_ = std::make_shared<sim::SimMt9v034>(clock, model_config);
  GICI_RETURN_IF_ERROR(backend.add_i2c_model("camera_i2c", p->model_));
  auto capture = backend.add_camera("camera");
  if (!capture.ok())
    return capture.error().with_context("camera");
  p->capture_ = std::move(*capture);
  auto i2c = backend.open_i2c("camera_i2c");
  if (!i2c.ok())
    return i2c.error().with_context("camera");
  p->i2c_ = std::move(*i2c);
  auto sensor = mt9v034::Mt9v034::probe(*p->i2c_, clock, config);
  if (!sensor.ok())
    return sensor.error().with_context("camera");
  p->sensor_ = std::move(*sensor);
  const mt9v034::FrameTiming timing = p->sensor_->frame_timing();
  p->expected_offset_ns_ = timing.exposure_ns / 2;

  p->camera_ = std::make_unique<sim::SimTriggeredCamera>(
      clock, p->model_, p->capture_, options.trigger_ns, options.lost, options.lossless,
      options.bound, options.wake);
  GICI_RETURN_IF_ERROR(p->camera_->start());
  p->ring_ = std::make_unique<CameraRing>(options.ring_frames);
  p->reader_ = std::make_unique<CameraReader>(*p->camera_, *p->ring_, p->data_ready_, p->released_,
                                              timing, p->sensor_.get());
  // Lossless: the frontend takes every frame (the capture waits for buffers
  // instead); in real time it takes the newest of a backlog of two.
  p->sink_ = std::make_unique<CameraFrameSink>(*p->ring_, *p->camera_, p->released_,
                                               options.lossless ? options.ring_frames : 2);
  if (options.frontend) {
    auto fe = vision::VisualFrontend::create(options.camera_model, options.frontend_config);
    if (!fe.ok())
      return fe.error().with_context("camera");
    p->frontend_ = std::move(*fe);
  }
  p->frames_.reserve(options.trigger_ns.size());
  p->options_ = std::move(options);
  return p;
}

void CameraPipeline::start(ThreadSetup& camera_thread, ThreadSetup& frontend_thread) {
  camera_thread_ = start_thread(camera_thread, [this] {
    status_ = reader_->run(kCameraWaitTimeoutNs);
    reader_done_.store(true, std::memory_order_release);
    data_ready_.notify();
    if (options_.wake)
      options_.wake();
  });
  frontend_thread_ = start_thread(frontend_thread, [this] { frontend_loop(); });
}

void CameraPipeline::frontend_loop() {
  for (;;) {
    const WakeSignal::Ticket ticket = data_ready_.prepare_wait();
    const bool done = reader_done_.load(std::memory_order_acquire);
    CameraFrame frame;
    if (sink_->take(frame)) {
      data_ready_.cancel_wait();
      std::uint64_t sum = 0;
      const hal::FrameView& v = frame.view;
      for (std::uint32_t y = 0; y < v.height_px; ++y) {
        const std::uint8_t* row = v.pixels.data() + std::size_t{y} * v.stride_bytes;
        for (std::uint32_t x = 0; x < v.width_px; ++x)
          sum += row[x];
      }
      const double pixels = static_cast<double>(v.width_px) * v.height_px;
      const double mean = pixels > 0 ? static_cast<double>(sum) / pixels : 0.0;
      // The frame's exposure-mid time against its trigger in the schedule
      // (an independent check of the stamp conversion).
      if (frame.sequence < options_.trigger_ns.size()) {
        const std::int64_t want = options_.trigger_ns[frame.sequence] + expected_offset_ns_;
        if (std::llabs(frame.exposure_mid_ns - want) > 2)
          ++mid_errors_;
      } else {
        ++mid_errors_;
      }
      CameraFrameRecord record{frame.sequence, frame.exposure_mid_ns, mean};
      if (frontend_)
        track(frame, record);
      if (frames_.size() < frames_.capacity())
        frames_.push_back(record);
      intensity_sum_ += mean;
      (void)sink_->release(frame);
      continue;
    }
    if (done) {
      data_ready_.cancel_wait();
      break;
    }
    data_ready_.wait(ticket);
  }
}

void CameraPipeline::track(const CameraFrame& frame, CameraFrameRecord& record) {
  const hal::FrameView& v = frame.view;
  const vision::ImageView image{v.pixels.data(), v.width_px, v.height_px, v.stride_bytes};
  const auto start = std::chrono::steady_clock::now();
  const vision::FrameMotion motion =
      options_.imu != nullptr ? imu_motion(frame.exposure_mid_ns) : vision::FrameMotion{};
  if (motion.has_rotation) {
    const Eigen::AngleAxisd aa(motion.R_cur_prev);
    const Eigen::Vector3d phi = aa.angle() * aa.axis();
    record.rotation_rad = {static_cast<float>(phi.x()), static_cast<float>(phi.y()),
                           static_cast<float>(phi.z())};
  }
  auto f = frontend_->track(image, static_cast<double>(frame.exposure_mid_ns) * 1e-9, motion);
  const auto end = std::chrono::steady_clock::now();
  record.track_ms = std::chrono::duration<float, std::milli>(end - start).count();
  if (!f.ok()) {
    ++frontend_errors_;
    GICI_LOG_WARN("camera: {}", f.error().message());
    return;
  }
  record.features = f->num_features;
  record.tracked = f->counts.tracked;
  record.keyframe = f->keyframe;
  features_sum_ += static_cast<double>(f->num_features);
}

namespace {

Eigen::Matrix3d exp_so3(const Eigen::Vector3d& phi) {
  const double angle = phi.norm();
  if (angle < 1e-12)
    return Eigen::Matrix3d::Identity();
  return Eigen::AngleAxisd(angle, phi / angle).toRotationMatrix();
}

}  // namespace

vision::FrameMotion CameraPipeline::imu_motion(std::int64_t t_ns) {
  Eigen::Vector3d bias = Eigen::Vector3d::Zero();
  ins::LcSnapshot nav;
  if (options_.nav != nullptr && options_.nav->try_read(&nav) &&
      nav.status == ins::LcStatus::kNavigating) {
    const Eigen::Vector3d b(nav.gyro_bias_rad_s[0], nav.gyro_bias_rad_s[1], nav.gyro_bias_rad_s[2]);
    // A bias beyond any the gyro can have is the estimate's fault: raw rates instead.
    if (b.allFinite() && b.norm() <= kMaxGyroBiasRadS) {
      bias = b;
      rotation_bias_ = true;
    } else {
      ++rotation_bias_refused_;
    }
  }
  const auto step = [&](const Eigen::Vector3d& rate, std::int64_t dt_ns) {
    return exp_so3((rate - bias) * (static_cast<double>(dt_ns) * 1e-9));
  };
  // Samples up to the frame; the step that crosses it is split, its part
  // after the frame starts the next interval.
  Eigen::Matrix3d next = Eigen::Matrix3d::Identity();
  bool split = false;
  ImuSample s;
  while (!split && options_.imu->try_pop(s)) {
    const Eigen::Vector3d w(s.gyro_rad_s[0], s.gyro_rad_s[1], s.gyro_rad_s[2]);
    const std::int64_t ts = s.t.ns();
    if (gyro_t_ns_ >= 0 && ts > gyro_t_ns_) {
      const Eigen::Vector3d mid = 0.5 * (gyro_rate_ + w);  // trapezoidal rate
      const std::int64_t until = std::clamp(t_ns, gyro_t_ns_, ts);
      r_prev_cur_ *= step(mid, until - gyro_t_ns_);
      if (ts > t_ns) {
        next = step(mid, ts - until);
        split = true;
      }
    }
    if (ts > gyro_t_ns_) {
      gyro_t_ns_ = ts;
      gyro_rate_ = w;
    }
  }
  if (!split && gyro_t_ns_ >= 0 && gyro_t_ns_ < t_ns) {
    // The samples up to the frame have not arrived yet: the last rate.
    r_prev_cur_ *= step(gyro_rate_, t_ns - gyro_t_ns_);
    gyro_t_ns_ = t_ns;
    if (have_frame_)
      ++rotation_extrapolated_;
  }
  vision::FrameMotion m;
  if (have_frame_ && gyro_t_ns_ >= 0) {
    m.has_rotation = true;
    m.R_cur_prev = options_.r_bc.transpose() * r_prev_cur_.transpose() * options_.r_bc;
    ++rotation_frames_;
    rotation_deg_max_ =
        std::max(rotation_deg_max_, Eigen::AngleAxisd(r_prev_cur_).angle() * kRadToDeg);
  }
  have_frame_ = gyro_t_ns_ >= 0;
  r_prev_cur_ = next;
  return m;
}

void CameraPipeline::stop() {
  if (reader_)
    reader_->stop();
  data_ready_.notify();
}

void CameraPipeline::join() {
  if (camera_thread_.joinable())
    camera_thread_.join();
  if (frontend_thread_.joinable())
    frontend_thread_.join();
}

bool CameraPipeline::reached(std::int64_t t_ns) const noexcept {
  return reader_done_.load(std::memory_order_acquire) || camera_->done() ||
         camera_->progress_ns() >= t_ns;
}

CameraReport CameraPipeline::report() const {
  CameraReport c;
  c.present = true;
  c.source = options_.source;
  const mt9v034::FrameTiming& t = sensor_->frame_timing();
  const double exposure_ms = static_cast<double>(t.exposure_ns) * 1e-6;
  c.sensor = options_.scene ? fmt::format(
                                  "MT9V034 752x480 GREY, snapshot mode, exposure {:.3f} ms, "
                                  "landmark scene",
                                  exposure_ms)
                            : fmt::format(
                                  "MT9V034 752x480 GREY, snapshot mode, exposure {:.3f} ms, "
                                  "pattern seed {}",
                                  exposure_ms, options_.pattern_seed);
  if (options_.scene) {
    c.scene = options_.scene->source();
    c.scene_landmarks = options_.scene->landmarks();
    c.scene_td_s = options_.scene->camera().td_s;
    c.scene_rendered = options_.scene->rendered();
    c.scene_refused = options_.scene->refused();
    c.scene_max_visible = options_.scene->max_visible();
  }
  c.lossless = options_.lossless;
  c.scheduled = camera_->scheduled();
  c.triggered = camera_->triggered();
  c.lost_link = camera_->lost();
  c.capture_dropped = camera_->capture_dropped();
  c.reader = reader_->stats();
  c.sink = sink_->counts();
  c.driver = sensor_->counters();
  c.driver_state = std::string(mt9v034::state_name(sensor_->state()));
  c.ring_capacity = ring_->capacity();
  c.ring_pushed = ring_->pushed_count();
  c.ring_overflow = ring_->overflow_count();
  c.ring_high_water = ring_->high_water();
  c.mean_intensity = c.sink.taken > 0 ? intensity_sum_ / static_cast<double>(c.sink.taken) : 0.0;
  c.mid_errors = mid_errors_;
  if (frontend_) {
    const vision::FrontendTotals& totals = frontend_->totals();
    c.frontend = true;
    c.frontend_frames = totals.frames;
    c.frontend_errors = frontend_errors_;
    c.keyframes = totals.keyframes;
    c.mean_features = totals.frames > 0 ? features_sum_ / static_cast<double>(totals.frames) : 0.0;
    c.inlier_ratio = totals.inlier_ratio();
    c.mean_track_length = totals.mean_track_length();
    c.imu_rotation = options_.imu != nullptr;
    c.rotation_frames = rotation_frames_;
    c.rotation_extrapolated = rotation_extrapolated_;
    c.rotation_bias = rotation_bias_;
    c.rotation_bias_refused = rotation_bias_refused_;
    c.rotation_deg_max = rotation_deg_max_;
    std::vector<float> ms;
    ms.reserve(frames_.size());
    for (const CameraFrameRecord& f : frames_)
      ms.push_back(f.track_ms);
    if (!ms.empty()) {
      std::sort(ms.begin(), ms.end());
      c.track_ms_median = ms[ms.size() / 2];
      c.track_ms_p99 = ms[std::min(ms.size() - 1, ms.size() * 99 / 100)];
      c.track_ms_max = ms.back();
    }
  }
  return c;
}

std::string format_camera_report(const CameraReport& c) {
  if (!c.present)
    return {};
  std::string out;
  out += fmt::format("camera: {} ({}), {}\n", c.source, c.sensor,
                     c.lossless ? "lossless" : "real time");
  out += fmt::format(
      "camera: {} frames scheduled, {} triggered, {} read, {} taken by the frontend (mean "
      "intensity {:.1f}, {} exposure-mid errors)\n",
      c.scheduled, c.triggered, c.reader.frames, c.sink.taken, c.mean_intensity, c.mid_errors);
  if (!c.scene.empty())
    out += fmt::format(
        "camera scene: {} ({} landmarks, td {} s): {} frames rendered, {} refused, up to {} "
        "landmarks in a frame\n",
        c.scene, c.scene_landmarks, c.scene_td_s, c.scene_rendered, c.scene_refused,
        c.scene_max_visible);
  out += fmt::format(
      "camera drops: {} lost on the link (fault), {} no free capture buffer, {} sequence gaps "
      "seen, {} ring full, {} late (released unseen)\n",
      c.lost_link, c.capture_dropped, c.reader.dropped_sensor, c.reader.dropped_ring_full,
      c.sink.dropped_late);
  out += fmt::format(
      "camera ring: capacity {}, pushed {}, high water {}, overflow {}; driver {}, {} health "
      "reads, {} faults\n",
      c.ring_capacity, c.ring_pushed, c.ring_high_water, c.ring_overflow, c.driver_state,
      c.driver.verify_reads, c.driver.faulty_checks);
  if (c.frontend)
    out += fmt::format(
        "camera frontend: {} frames tracked ({} refused), {:.1f} features per frame, {} "
        "keyframes, RANSAC inlier ratio {:.3f}, finished tracks {:.1f} frames long; {:.2f} ms "
        "per frame (median), p99 {:.2f} ms, max {:.2f} ms\n",
        c.frontend_frames, c.frontend_errors, c.mean_features, c.keyframes, c.inlier_ratio,
        c.mean_track_length, c.track_ms_median, c.track_ms_p99, c.track_ms_max);
  else
    out += "camera frontend: off (camera.frontend: false)\n";
  if (c.frontend && c.imu_rotation)
    out += fmt::format(
        "camera IMU rotation: {} frames given one ({} extrapolated at the end), largest {:.2f} "
        "deg between frames, gyro bias {} ({} frames refused the navigation's, over 5 deg/s)\n",
        c.rotation_frames, c.rotation_extrapolated, c.rotation_deg_max,
        c.rotation_bias ? "from the navigation" : "not at hand (raw gyro)",
        c.rotation_bias_refused);
  else if (c.frontend)
    out += "camera IMU rotation: none\n";
  return out;
}

}  // namespace gici::fw
