// The simulated camera's files (gici-sim with camera.landmarks: true;
// docs/formats.md):
//   landmarks.csv  "id,x_m,y_m,z_m": every landmark of the field, ECEF (m);
//   features.csv   "gps_week,gps_tow_s,frame,id,u_px,v_px,x,y": one line per
//                  (frame, landmark seen): the frame's stamp (GPS time, the
//                  convention of imu.csv; the true exposure mid is the stamp
//                  + td_s), the frame index, the landmark id, its pixel (with
//                  the pixel noise, through the lens distortion) and the
//                  normalised undistorted coordinates of that pixel.
// Both begin with '#' comment lines and the header line given above.
//
// The readers accept exactly what the writers write; an error names the
// source, the line and the reason (wrong header, a field count other than
// the header's, a value that is not a number or out of range, a duplicate
// landmark id, a stamp before the previous line's, a frame index that goes
// back).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "gici/core/result.hpp"
#include "gici/core/time.hpp"

namespace gici::scenario {

struct Landmark {
  std::uint32_t id = 0;
  Eigen::Vector3d p_ecef_m = Eigen::Vector3d::Zero();
};

struct FeatureObservation {
  GpsTime stamp;  // true exposure mid = stamp + td_s
  std::uint64_t frame = 0;
  std::uint32_t id = 0;                             // the landmark's
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();  // distorted, with noise
  Eigen::Vector2d xy = Eigen::Vector2d::Zero();     // normalised undistorted of `pixel`
};

inline constexpr std::string_view kLandmarksHeader = "id,x_m,y_m,z_m";
inline constexpr std::string_view kFeaturesHeader = "gps_week,gps_tow_s,frame,id,u_px,v_px,x,y";

// One line of each (with its newline).
std::string format_landmark_line(const Landmark& l);
std::string format_feature_line(const FeatureObservation& f);

Result<std::vector<Landmark>> parse_landmarks_csv(std::string_view text, std::string_view source);
Result<std::vector<Landmark>> read_landmarks_csv(const std::string& path);
Result<std::vector<FeatureObservation>> parse_features_csv(std::string_view text,
                                                           std::string_view source);
Result<std::vector<FeatureObservation>> read_features_csv(const std::string& path);

}  // namespace gici::scenario
