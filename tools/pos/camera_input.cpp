#include "camera_input.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "gici/scenario/camera_files.hpp"

namespace gici::pos {
namespace {

// Reads the keys of one YAML map; the first error is kept with its line.
struct KeyReader {
  std::string source;
  Status error = Status::success();

  bool fail(const YAML::Node& at, const std::string& what) {
    if (error.ok())
      error = make_error(Errc::kInvalidArgument, "{}:{}: {}", source, at.Mark().line + 1, what);
    return false;
  }
  YAML::Node need(const YAML::Node& map, const char* key, const char* section) {
    if (!error.ok())
      return {};
    if (!map.IsMap()) {
      fail(map, fmt::format("{}: expected a map", section));
      return {};
    }
    YAML::Node n = map[key];
    if (!n)
      fail(map, fmt::format("{}: '{}' missing", section, key));
    return n;
  }
  bool number(const YAML::Node& map, const char* key, const char* section, double* out) {
    const YAML::Node n = need(map, key, section);
    if (!n)
      return false;
    try {
      *out = n.as<double>();
    } catch (const YAML::Exception&) {
      return fail(n, fmt::format("{}: '{}' is not a number", section, key));
    }
    if (!std::isfinite(*out))
      return fail(n, fmt::format("{}: '{}' is not finite", section, key));
    return true;
  }
  bool vec3(const YAML::Node& n, const std::string& what, Eigen::Vector3d* out) {
    if (!n.IsSequence() || n.size() != 3)
      return fail(n, what + ": expected three numbers");
    for (std::size_t i = 0; i < 3; ++i) {
      try {
        (*out)(static_cast<Eigen::Index>(i)) = n[i].as<double>();
      } catch (const YAML::Exception&) {
        return fail(n[i], what + ": not a number");
      }
      if (!std::isfinite((*out)(static_cast<Eigen::Index>(i))))
        return fail(n[i], what + ": not finite");
    }
    return true;
  }
};

}  // namespace

Result<CameraInput> parse_camera_yaml(std::string_view text, std::string_view source) {
  YAML::Node root;
  try {
    root = YAML::Load(std::string(text));
  } catch (const YAML::Exception& e) {
    return make_error(Errc::kParse, "{}:{}: not YAML: {}", source, e.mark.line + 1, e.msg);
  }
  KeyReader r{std::string(source)};
  CameraInput c;
  if (!root.IsMap() || !root["camera"])
    return make_error(Errc::kInvalidArgument, "{}:1: no 'camera' section", source);
  try {
    const YAML::Node cam = root["camera"];
    const YAML::Node in = r.need(cam, "intrinsics", "camera");
    if (in && r.number(in, "fx", "camera intrinsics", &c.fx_px) &&
        r.number(in, "fy", "camera intrinsics", &c.fy_px) && (!(c.fx_px > 0.0) || !(c.fy_px > 0.0)))
      r.fail(in, "camera intrinsics: fx and fy must be positive");
    const YAML::Node mount = r.need(cam, "mount", "camera");
    const YAML::Node rows = mount ? r.need(mount, "r_bc", "camera mount") : YAML::Node();
    if (rows) {
      if (!rows.IsSequence() || rows.size() != 3) {
        r.fail(rows, "camera mount: r_bc: expected three rows of three numbers");
      } else {
        for (std::size_t i = 0; i < 3 && r.error.ok(); ++i) {
          Eigen::Vector3d row;
          if (r.vec3(rows[i], fmt::format("camera mount: r_bc row {}", i + 1), &row))
            c.r_b_c.row(static_cast<Eigen::Index>(i)) = row.transpose();
        }
        if (r.error.ok() &&
            ((c.r_b_c.transpose() * c.r_b_c - Eigen::Matrix3d::Identity()).norm() > 1e-6 ||
             c.r_b_c.determinant() < 0.0))
          r.fail(rows, "camera mount: r_bc is not a rotation (orthonormal, determinant +1)");
      }
    }
    const YAML::Node p = mount ? r.need(mount, "p_bc_m", "camera mount") : YAML::Node();
    if (p)
      r.vec3(p, "camera mount: p_bc_m", &c.p_b_c_m);
    if (r.number(cam, "td_s", "camera", &c.td_s) && std::abs(c.td_s) > 1.0)
      r.fail(cam["td_s"], "camera: td_s beyond 1 s");
    if (r.number(cam, "pixel_sigma_px", "camera", &c.pixel_sigma_px) &&
        !(c.pixel_sigma_px > 0.0 && c.pixel_sigma_px <= 100.0))
      r.fail(cam["pixel_sigma_px"], "camera: pixel_sigma_px must be in (0, 100]");
  } catch (const YAML::Exception& e) {
    return make_error(Errc::kParse, "{}:{}: {}", source, e.mark.line + 1, e.msg);
  }
  if (!r.error.ok())
    return r.error.error();
  return c;
}

Result<CameraInput> read_camera_yaml(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in)
    return make_error(Errc::kIo, "{}: cannot be read", path);
  std::ostringstream text;
  text << in.rdbuf();
  return parse_camera_yaml(text.str(), path);
}

Result<FeatureFrames> read_feature_frames(const std::string& path, double sigma_px) {
  if (!std::ifstream(path))
    return make_error(Errc::kIo, "{}: cannot be read", path);
  auto obs = scenario::read_features_csv(path);
  if (!obs)
    return obs.error();
  FeatureFrames out;
  out.features.reserve(obs->size());
  for (std::size_t i = 0; i < obs->size(); ++i) {
    const scenario::FeatureObservation& o = (*obs)[i];
    if (i == 0 || o.frame != (*obs)[i - 1].frame) {
      if (!out.stamps.empty() && !(o.stamp > out.stamps.back()))
        return make_error(Errc::kInvalidArgument,
                          "{}: frame {} has the stamp of the frame before it ({} s of week)", path,
                          o.frame, o.stamp.tow_s());
      out.stamps.push_back(o.stamp);
      out.begin.push_back(static_cast<std::uint32_t>(out.features.size()));
    } else if (o.stamp != out.stamps.back()) {
      return make_error(Errc::kInvalidArgument, "{}: frame {} has two stamps", path, o.frame);
    }
    out.features.push_back(vision::FrameFeature{o.id, o.xy, sigma_px});
  }
  out.begin.push_back(static_cast<std::uint32_t>(out.features.size()));
  if (out.stamps.empty())
    return make_error(Errc::kInvalidArgument, "{}: no feature", path);
  return out;
}

}  // namespace gici::pos
