// The camera of a replay folder (replay.yaml camera): the MT9V034 in
// snapshot mode, triggered at the recording's frame times (board time), its
// driver on the simulated I2C bus, the capture (SimCamera, 4 buffers of
// 752x480 GREY), and two threads:
//
//   camera thread:    CameraReader (camera_stage.hpp): frame -> exposure-mid
//                     time -> CameraRing (SPSC); the driver's health check
//                     after each frame
//   frontend thread:  CameraFrameSink: takes each frame, records its
//                     exposure-mid time and the mean of its pixels, runs the
//                     visual frontend (estimator/vision frontend.hpp) on it
//                     (camera.frontend) with the IMU rotation since the
//                     previous frame (camera.imu_rotation, below), times
//                     that call (steady clock), releases the frame.
//
// IMU rotation: the estimator thread copies each IMU sample (body frame)
// into an SPSC ring (Options::imu, never waited for: a full ring counts the
// sample lost); the frontend thread pops the samples up to the frame's
// exposure mid and integrates the gyro (trapezoidal rate, minus the
// navigation's gyro bias when its LatestValue has one while navigating and
// it is within 5 deg/s, else raw), the rest
// of the interval extrapolated at the last rate when the samples have not
// arrived yet; R_cur_prev = R_bc^T R_prev_cur^T R_bc with the camera mount
// R_bc. The frontend's output then depends on the threads' timing (the
// navigation does not: nothing flows back).
//
// Drops by cause: lost on the link (the camera_drop fault; the reader sees
// the sequence gap), no free capture buffer (real time only; a lossless
// replay holds the frame back instead), ring full, released unseen by the
// frontend (late). Everything is allocated in create(); the frame records
// are kept in a store sized for the schedule.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "gici/core/imu.hpp"
#include "gici/core/latest_value.hpp"
#include "gici/core/result.hpp"
#include "gici/core/spsc_ring.hpp"
#include "gici/core/wake_signal.hpp"
#include "gici/estimator/ins/loose_coupling.hpp"
#include "gici/estimator/vision/frontend.hpp"
#include "gici/fw/camera_stage.hpp"
#include "gici/fw/landmark_scene.hpp"
#include "gici/fw/threads.hpp"
#include "gici/mt9v034/mt9v034.hpp"
#include "gici/sim/sim_triggered_camera.hpp"

namespace gici::sim {
class SimBackend;
}  // namespace gici::sim

namespace gici::fw {

struct CameraReport {
  bool present = false;
  std::string source;  // the frame-time file
  std::string sensor;  // what the driver set up
  // A simulated folder's landmark field (landmark_scene.hpp) in place of the test pattern.
  std::string scene;  // landmarks.csv, "" without
  std::size_t scene_landmarks = 0;
  double scene_td_s = 0.0;
  std::uint64_t scene_rendered = 0;  // frames drawn
  std::uint64_t scene_refused = 0;
  std::size_t scene_max_visible = 0;  // landmarks drawn in one frame, at most
  bool lossless = false;
  std::uint64_t scheduled = 0;        // frames in the recording
  std::uint64_t triggered = 0;        // exposure pulses given to the sensor
  std::uint64_t lost_link = 0;        // camera_drop fault: never captured
  std::uint64_t capture_dropped = 0;  // no free capture buffer
  CameraReaderStats reader;
  CameraSinkCounts sink;
  mt9v034::Mt9v034Counters driver;
  std::string driver_state;
  std::size_t ring_capacity = 0;
  std::uint64_t ring_pushed = 0;
  std::uint64_t ring_overflow = 0;
  std::size_t ring_high_water = 0;
  double mean_intensity = 0.0;   // over the frames taken, of each frame's pixel mean
  std::uint64_t mid_errors = 0;  // exposure-mid not at trigger + exposure / 2
  // The visual frontend (camera.frontend).
  bool frontend = false;
  std::uint64_t frontend_frames = 0;  // frames tracked
  std::uint64_t frontend_errors = 0;  // frames the frontend refused (logged)
  std::uint64_t keyframes = 0;
  double mean_features = 0.0;  // per frame tracked
  double inlier_ratio = 0.0;
  double mean_track_length = 0.0;           // finished tracks, frames
  bool imu_rotation = false;                // handed to the frontend
  std::uint64_t rotation_frames = 0;        // frames given a rotation
  std::uint64_t rotation_extrapolated = 0;  // of them with samples missing at the end
  bool rotation_bias = false;               // the navigation's gyro bias was at hand
  std::uint64_t rotation_bias_refused = 0;  // frames whose navigation bias was beyond 5 deg/s
  double rotation_deg_max = 0.0;            // the largest between two frames
  double track_ms_median = 0.0;             // wall time of one frame's track()
  double track_ms_p99 = 0.0;
  double track_ms_max = 0.0;
};

// What the frontend recorded of one frame.
struct CameraFrameRecord {
  std::uint64_t sequence = 0;
  std::int64_t exposure_mid_ns = 0;
  double mean_intensity = 0.0;
  int features = 0;  // the visual frontend's (0 without it)
  int tracked = 0;   // of them carried over from the previous frame
  bool keyframe = false;
  float track_ms = 0.0f;  // wall time of the frontend's call
  // The IMU rotation handed over (camera.imu_rotation): R_cur_prev as a
  // rotation vector in the camera frame (rad); zero without one.
  std::array<float, 3> rotation_rad{};
};

class CameraPipeline {
 public:
  struct Options {
    std::string source;
    std::vector<std::int64_t> trigger_ns;  // exposure starts, board time
    std::vector<bool> lost;                // per frame (empty: none)
    double exposure_ms = 4.0;
    std::uint64_t pattern_seed = 1;
    bool lossless = false;
    sim::SimTriggeredCamera::Bound bound;  // lossless replay: waits held to the other inputs
    std::function<void()> wake;
    std::size_t ring_frames = 8;
    bool frontend = true;  // camera.frontend
    vision::FrontendConfig frontend_config;
    vision::PinholeRadtan camera_model;  // the MT9V034 behind its lens
    // What the sensor sees (null: its test pattern); its camera replaces camera_model.
    std::shared_ptr<LandmarkScene> scene;
    // The IMU rotation (null ring: none). The mount: camera axes in the body frame.
    SpscRing<ImuSample>* imu = nullptr;
    const LatestValue<ins::LcSnapshot>* nav = nullptr;
    Eigen::Matrix3d r_bc = scenario::CameraMount{}.r_bc;
  };
  // Adds the sensor model to `backend` ("camera_i2c", "camera"), brings the
  // driver up (on the calling thread: nothing else moves the clock yet).
  static Result<std::unique_ptr<CameraPipeline>> create(sim::SimBackend& backend,
                                                        sim::SimClock& clock, Options options);
  ~CameraPipeline();

  void start(ThreadSetup& camera_thread, ThreadSetup& frontend_thread);
  void stop();  // any thread
  void join();
  // Lockstep: the camera has played its schedule up to t_ns (or ended).
  [[nodiscard]] bool reached(std::int64_t t_ns) const noexcept;
  [[nodiscard]] CameraReport report() const;
  [[nodiscard]] const std::vector<CameraFrameRecord>& frames() const noexcept { return frames_; }
  [[nodiscard]] Status status() const { return status_; }

 private:
  CameraPipeline() = default;
  void frontend_loop();
  void track(const CameraFrame& frame, CameraFrameRecord& record);
  // The rotation since the previous frame, from the IMU ring.
  vision::FrameMotion imu_motion(std::int64_t t_ns);

  Options options_;
  std::shared_ptr<sim::SimMt9v034> model_;
  std::shared_ptr<sim::SimCamera> capture_;
  std::unique_ptr<hal::I2cDevice> i2c_;
  std::unique_ptr<mt9v034::Mt9v034> sensor_;
  std::unique_ptr<sim::SimTriggeredCamera> camera_;
  std::unique_ptr<CameraRing> ring_;
  WakeSignal data_ready_;
  WakeSignal released_;
  std::unique_ptr<CameraReader> reader_;
  std::unique_ptr<CameraFrameSink> sink_;
  std::unique_ptr<vision::VisualFrontend> frontend_;
  std::atomic<bool> reader_done_{false};
  std::vector<CameraFrameRecord> frames_;
  double intensity_sum_ = 0.0;
  double features_sum_ = 0.0;
  std::uint64_t frontend_errors_ = 0;
  std::uint64_t mid_errors_ = 0;
  std::int64_t expected_offset_ns_ = 0;  // exposure_ns / 2
  std::size_t next_expected_ = 0;
  // IMU integration (frontend thread).
  Eigen::Matrix3d r_prev_cur_ = Eigen::Matrix3d::Identity();  // body, since the previous frame
  std::int64_t gyro_t_ns_ = -1;                               // integrated up to
  Eigen::Vector3d gyro_rate_ = Eigen::Vector3d::Zero();       // at gyro_t_ns_
  bool have_frame_ = false;
  std::uint64_t rotation_frames_ = 0;
  std::uint64_t rotation_extrapolated_ = 0;
  bool rotation_bias_ = false;
  std::uint64_t rotation_bias_refused_ = 0;
  double rotation_deg_max_ = 0.0;
  Status status_;
  std::thread camera_thread_;
  std::thread frontend_thread_;
};

[[nodiscard]] std::string format_camera_report(const CameraReport& c);

}  // namespace gici::fw
