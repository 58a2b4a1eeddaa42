// The simulated camera's feature list and landmark field (features.csv,
// landmarks.csv; host/sim/scenario camera_files.hpp) on arbitrary bytes:
// each parses or gives an error naming the source; a parsed feature list has
// finite values in their ranges, frames and stamps increasing together, and
// formats back into lines that parse to the same observations; a parsed field
// has unique ids.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>
#include <unordered_set>

#include "gici/scenario/camera_files.hpp"

namespace {

void check_features(std::string_view text) {
  using namespace gici::scenario;
  auto f = parse_features_csv(text, "features.csv");
  if (!f.ok()) {
    if (f.error().message().find("features.csv") == std::string_view::npos)
      std::abort();
    return;
  }
  std::string again = std::string(kFeaturesHeader) + "\n";
  for (std::size_t i = 0; i < f->size(); ++i) {
    const FeatureObservation& o = (*f)[i];
    if (!o.pixel.allFinite() || !o.xy.allFinite())
      std::abort();
    if (i > 0 && (o.frame < (*f)[i - 1].frame || o.stamp < (*f)[i - 1].stamp))
      std::abort();
    again += format_feature_line(o);
  }
  auto back = parse_features_csv(again, "features.csv (again)");
  if (!back.ok() || back->size() != f->size())
    std::abort();
  for (std::size_t i = 0; i < f->size(); ++i) {
    const FeatureObservation& a = (*f)[i];
    const FeatureObservation& b = (*back)[i];
    if (a.frame != b.frame || a.id != b.id || a.stamp != b.stamp ||
        (a.pixel - b.pixel).cwiseAbs().maxCoeff() > 1e-6 ||
        (a.xy - b.xy).cwiseAbs().maxCoeff() > 1e-9)
      std::abort();
  }
}

void check_landmarks(std::string_view text) {
  using namespace gici::scenario;
  auto l = parse_landmarks_csv(text, "landmarks.csv");
  if (!l.ok()) {
    if (l.error().message().find("landmarks.csv") == std::string_view::npos)
      std::abort();
    return;
  }
  std::unordered_set<std::uint32_t> ids;
  for (const Landmark& m : *l)
    if (!ids.insert(m.id).second || !m.p_ecef_m.allFinite())
      std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  check_features(text);
  check_landmarks(text);
  return 0;
}
