// gici-pos job file (YAML, tools/pos/pos_config.hpp) on arbitrary bytes: load
// into the settings, then turn them into run options. Either step may reject
// the input; neither may crash, and a loaded file must give the same settings
// when written back and loaded again. That last check is made for text that
// is valid UTF-8 only: strings with other bytes do not survive
// config::to_yaml() -> load() (the YAML emitter's business; open, see
// docs/formats.md). The same bytes also go through the --exclude-file
// satellite list parser.
#include <cstdint>
#include <cstdlib>
#include <string_view>

#include "gici/core/config_yaml.hpp"
#include "pos_config.hpp"

namespace {

bool valid_utf8(std::string_view s) {
  // RFC 3629: no overlong forms, no surrogates, nothing above U+10FFFF.
  std::size_t i = 0;
  while (i < s.size()) {
    const auto c = static_cast<unsigned char>(s[i]);
    std::size_t n = 0;
    unsigned char lo = 0x80;
    unsigned char hi = 0xBF;
    if (c < 0x80) {
      n = 1;
    } else if (c >= 0xC2 && c <= 0xDF) {
      n = 2;
    } else if (c >= 0xE0 && c <= 0xEF) {
      n = 3;
      if (c == 0xE0)
        lo = 0xA0;
      if (c == 0xED)
        hi = 0x9F;
    } else if (c >= 0xF0 && c <= 0xF4) {
      n = 4;
      if (c == 0xF0)
        lo = 0x90;
      if (c == 0xF4)
        hi = 0x8F;
    } else {
      return false;
    }
    if (i + n > s.size())
      return false;
    for (std::size_t k = 1; k < n; ++k) {
      const auto b = static_cast<unsigned char>(s[i + k]);
      if (b < (k == 1 ? lo : 0x80) || b > (k == 1 ? hi : 0xBF))
        return false;
    }
    i += n;
  }
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace gici;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  // The --exclude-file list parser on the same bytes: every satellite it
  // returns is a valid one.
  auto listed = pos::parse_satellite_list(text, "fuzz.txt");
  if (listed.ok()) {
    for (const SatId sat : *listed) {
      if (sat.prn == 0)
        std::abort();
    }
  }
  pos::PosArgs args;
  if (!config::load(text, "fuzz.yaml", args).ok())
    return 0;
  args.exclude_file.clear();  // a path from the input is not opened
  auto options = pos::to_options(args);
  if (options.ok() && options->spp.elevation_mask_rad < 0.0)
    std::abort();
  if (!valid_utf8(text))
    return 0;
  // YAML 1.2 streams hold printable characters only (c-printable: no C0
  // controls but tab, LF and CR, no DEL); yaml-cpp reads others leniently, and
  // such text is not a YAML document to round-trip.
  for (const char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if ((u < 0x20 && u != '\t' && u != '\n' && u != '\r') || u == 0x7f)
      return 0;
  }
  auto yaml = config::to_yaml(args);
  if (!yaml.ok())
    return 0;  // e.g. a value the writer cannot represent
  pos::PosArgs again;
  if (!config::load(*yaml, "fuzz-again.yaml", again).ok())
    std::abort();
  if (again.inputs != args.inputs || again.systems != args.systems ||
      again.elevation_mask_deg != args.elevation_mask_deg || again.quiet != args.quiet)
    std::abort();
  return 0;
}
