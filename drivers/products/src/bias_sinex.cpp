#include "gici/products/bias_sinex.hpp"

#include <fmt/format.h>

#include <cstdio>

#include "columns.hpp"
#include "sinex_blocks.hpp"

namespace gici::products {
namespace {

using detail::column;
using detail::Field;
using detail::line_error;
using detail::shown;
using detail::starts_with;
using detail::trim;

class BiasReader {
 public:
  explicit BiasReader(rinex::LineSource& source) : src_(source) {}

  Result<BiasSinexFile> run() {
    static constexpr detail::SinexFrame kFrame{"Bias-SINEX", "%=BIA", "%=ENDBIA"};
    GICI_RETURN_IF_ERROR(detail::read_sinex_header(src_, kFrame, file_.version, file_.agency));
    if (file_.version < 0.0 || file_.version >= 2.0)
      return bad("unsupported Bias-SINEX version {} (0.01 and 1.x are)", file_.version);
    GICI_RETURN_IF_ERROR(detail::walk_sinex_blocks(
        src_, kFrame,
        [this](std::string_view block, std::string_view line) -> Status {
          if (block == "BIAS/DESCRIPTION" && trim(column(line, 1, 39)) == "TIME_SYSTEM") {
            auto ts = parse_time_system(column(line, 41, 3));
            if (!ts.ok())
              return bad("{}", ts.error().message());
            file_.time_system = *ts;
          } else if (block == "BIAS/SOLUTION") {
            return record(line);
          }
          return Status::success();
        },
        [](std::string_view) -> Status { return Status::success(); }));
    file_.biases.finalize();
    return std::move(file_);
  }

 private:
  template <typename... Args>
  Error bad(fmt::format_string<Args...> format, Args&&... args) const {
    return line_error(Errc::kParse, src_, format, std::forward<Args>(args)...);
  }

  // *BIAS SVN_ PRN STATION__ OBS1 OBS2 BIAS_START____ BIAS_END______ UNIT
  // __ESTIMATED_VALUE____ _STD_DEV___
  Status record(std::string_view line) {
    SignalBias b;
    const std::string_view kind = trim(column(line, 1, 4));
    if (kind == "DSB")
      b.kind = BiasKind::kDsb;
    else if (kind == "ISB")
      b.kind = BiasKind::kIsb;
    else if (kind == "OSB")
      b.kind = BiasKind::kOsb;
    else
      return bad("unknown bias type '{}' (DSB, ISB, OSB)", shown(kind));

    const std::string_view prn = trim(column(line, 11, 3));
    if (prn.empty())
      return bad("no PRN / system");
    auto system = system_from_rinex_letter(prn[0]);
    if (!system.ok()) {
      if (prn[0] >= 'A' && prn[0] <= 'Z') {
        ++file_.unsupported_records;  // e.g. LEOs ("L01")
        return {};
      }
      return bad("bad PRN '{}'", shown(prn));
    }
    b.system = *system;
    if (prn.size() == 3) {
      auto sat = parse_sat_id(prn);
      if (!sat.ok()) {
        ++file_.unsupported_records;
        return {};
      }
      b.sat = *sat;
    } else if (prn.size() != 1) {
      return bad("bad PRN '{}'", shown(prn));
    }
    b.station = std::string(trim(column(line, 15, 9)));
    if (!b.sat && b.station.empty())
      return bad("bias of system {} without a satellite or a station", prn);

    const std::string_view obs1 = trim(column(line, 25, 4));
    const std::string_view obs2 = trim(column(line, 30, 4));
    if (obs1.size() != 3)
      return bad("bad OBS1 '{}'", shown(obs1));
    if ((b.kind == BiasKind::kOsb) != obs2.empty())
      return bad("{} with OBS2 '{}': OSB has one observable, DSB and ISB two", kind, shown(obs2));
    auto o1 = parse_observation_type(b.system, obs1);
    if (!o1.ok()) {
      ++file_.unsupported_records;
      return {};
    }
    b.obs1 = *o1;
    if (!obs2.empty()) {
      if (obs2.size() != 3)
        return bad("bad OBS2 '{}'", shown(obs2));
      auto o2 = parse_observation_type(b.system, obs2);
      if (!o2.ok()) {
        ++file_.unsupported_records;
        return {};
      }
      b.obs2 = *o2;
    }

    GpsTime t;
    if (detail::parse_doy_time(column(line, 35, 14), file_.time_system, t) != Field::kOk)
      return bad("bad BIAS_START '{}'", shown(column(line, 35, 14)));
    b.start = t;
    const Field end = detail::parse_doy_time(column(line, 50, 14), file_.time_system, t);
    if (end == Field::kBad)
      return bad("bad BIAS_END '{}'", shown(column(line, 50, 14)));
    if (end == Field::kOk) {
      if (!(b.start < t))
        return bad("BIAS_END is not after BIAS_START");
      b.end = t;
    }
    const std::string_view unit = trim(column(line, 65, 4));
    if (unit == "ns")
      b.unit = BiasUnit::kNanoseconds;
    else if (unit == "cyc")
      b.unit = BiasUnit::kCycles;
    else
      return bad("unknown unit '{}' (ns, cyc)", shown(unit));
    if (b.unit == BiasUnit::kCycles && b.obs1.kind != ObservationKind::kPhase)
      return bad("unit cyc for the code observable {}", obs1);

    std::string_view rest = column(line, 69, 200);
    const std::string_view value = detail::next_token(rest);
    const std::string_view sigma = detail::next_token(rest);
    if (detail::parse_double(value, b.value) != Field::kOk)
      return bad("bad estimated value '{}'", shown(value));
    if (detail::parse_double(sigma, b.sigma) == Field::kBad)
      return bad("bad standard deviation '{}'", shown(sigma));

    (b.kind == BiasKind::kDsb ? file_.dsb : b.kind == BiasKind::kIsb ? file_.isb : file_.osb)++;
    file_.biases.add(std::move(b));
    return {};
  }

  rinex::LineSource& src_;
  BiasSinexFile file_;
};

}  // namespace

namespace {

// "YYYY:DDD:SSSSS" of a GPST time (whole seconds).
Result<std::string> doy_time(GpsTime t) {
  const CivilTime c = t.to_civil();
  if (c.year < 1980 || c.year > 2099)
    return make_error(Errc::kInvalidArgument, "bias-sinex: time of year {} outside 1980-2099",
                      c.year);
  const std::int64_t sod = c.hour * 3600 + c.minute * 60 + c.second_ns / 1'000'000'000;
  return fmt::format("{:04d}:{:03d}:{:05d}", c.year, day_of_year(c.year, c.month, c.day), sod);
}

const char* kind_name(BiasKind k) noexcept {
  return k == BiasKind::kDsb ? "DSB" : k == BiasKind::kIsb ? "ISB" : "OSB";
}

}  // namespace

Result<std::string> format_bias_sinex(const SignalBiasSet& biases, const std::string& agency,
                                      GpsTime created) {
  std::optional<GpsTime> first, last;
  bool absolute = false;
  for (const SignalBias& b : biases.entries()) {
    first = first && *first < b.start ? *first : b.start;
    const GpsTime end = b.end.value_or(b.start);
    last = last && end < *last ? *last : end;
    absolute = absolute || b.kind == BiasKind::kOsb;
  }
  auto made = doy_time(created);
  auto from = doy_time(first.value_or(created));
  auto to = doy_time(last.value_or(created));
  if (!made.ok() || !from.ok() || !to.ok())
    return !made.ok() ? made.error() : !from.ok() ? from.error() : to.error();
  const std::string agc = fmt::format("{:<3.3}", agency);
  std::string out = fmt::format("%=BIA 1.00 {} {} {} {} {} C {:08d}\n", agc, *made, agc, *from, *to,
                                biases.size());
  out += "+BIAS/DESCRIPTION\n";
  out += fmt::format(" {:<40}G\n", "TIME_SYSTEM");
  out += fmt::format(" {:<40}{}\n", "BIAS_MODE", absolute ? "ABSOLUTE" : "RELATIVE");
  out += "-BIAS/DESCRIPTION\n+BIAS/SOLUTION\n";
  out +=
      "*BIAS SVN_ PRN STATION__ OBS1 OBS2 BIAS_START____ BIAS_END______ UNIT "
      "__ESTIMATED_VALUE____ _STD_DEV___\n";
  for (const SignalBias& b : biases.entries()) {
    if (b.station.size() > 9)
      return make_error(Errc::kInvalidArgument, "bias-sinex: station name '{}' over 9 characters",
                        b.station);
    auto start = doy_time(b.start);
    if (!start.ok())
      return start.error();
    std::string end(14, ' ');
    if (b.end) {
      auto e = doy_time(*b.end);
      if (!e.ok())
        return e.error();
      end = *e;
    }
    // SVN: not known here; the PRN stands in (the reader does not use it).
    const std::string prn =
        b.sat ? std::string(to_rinex(*b.sat).view()) : std::string(1, rinex_letter(b.system));
    const std::string svn = b.sat ? prn.substr(0, 1) + "0" + prn.substr(1) : std::string();
    const std::string obs2 = b.obs2 ? std::string(to_rinex(*b.obs2).view()) : std::string();
    out += fmt::format(" {:<4} {:<4} {:<3} {:<9} {:<4} {:<4} {} {} {:<4} {:>21.14E} {:>11.5E}\n",
                       kind_name(b.kind), svn, prn, b.station, to_rinex(b.obs1).view(), obs2,
                       *start, end, b.unit == BiasUnit::kCycles ? "cyc" : "ns", b.value, b.sigma);
  }
  out += "-BIAS/SOLUTION\n%=ENDBIA\n";
  return out;
}

Status write_bias_sinex_file(const std::string& path, const SignalBiasSet& biases,
                             const std::string& agency, GpsTime created) {
  auto text = format_bias_sinex(biases, agency, created);
  if (!text.ok())
    return text.error();
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr)
    return make_error(Errc::kIo, "{}: cannot be written", path);
  const bool ok = std::fwrite(text->data(), 1, text->size(), f) == text->size();
  const bool closed = std::fclose(f) == 0;
  if (!ok || !closed)
    return make_error(Errc::kIo, "{}: write failed", path);
  return Status::success();
}

Result<BiasSinexFile> read_bias_sinex(rinex::LineSource& source) {
  return BiasReader(source).run();
}

Result<BiasSinexFile> read_bias_sinex_file(const std::string& path) {
  auto source = rinex::TextSource::open(path);
  if (!source.ok())
    return source.error();
  return read_bias_sinex(**source);
}

}  // namespace gici::products
