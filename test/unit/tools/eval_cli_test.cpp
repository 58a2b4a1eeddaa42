// The gici-eval command as a user runs it: the built binary in a child
// process, its exit status and output; JSON output parsed back with a small
// independent JSON reader; --plot checked for a PNG when matplotlib exists.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <variant>
#include <vector>

#include "../../support/gici_test_emulator.hpp"
#include "gici/core/geodesy.hpp"
#include "gici/solution/pos_file.hpp"

namespace {

namespace fs = std::filesystem;
using gici::Result;

const std::string kBinary =
    gici::test::emulator_prefix() + std::string(GICI_BINARY_DIR) + "/tools/eval/gici-eval";
const fs::path kReference =
    fs::path(GICI_SHARED_DATA_DIR) / "rtk-kamakura" / "reference_rtklib_fwdbwd_fixhold.pos";

struct Outcome {
  int exit_code = -1;
  std::string out;
  std::string err;
};

Outcome run(const std::string& args) {
  const fs::path dir = fs::temp_directory_path() / ("gici_eval_cli_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const std::string cmd =
      kBinary + " " + args + " >" + (dir / "out").string() + " 2>" + (dir / "err").string();
  const int status = std::system(cmd.c_str());
  Outcome o;
  o.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  auto slurp = [](const fs::path& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
  };
  o.out = slurp(dir / "out");
  o.err = slurp(dir / "err");
  fs::remove_all(dir);
  return o;
}

// --- a minimal JSON reader (objects, arrays, strings, numbers, null, booleans) ---
struct Json;
using JsonObject = std::map<std::string, Json>;
using JsonArray = std::vector<Json>;
struct Json {
  std::variant<std::nullptr_t, bool, double, std::string, std::shared_ptr<JsonArray>,
               std::shared_ptr<JsonObject>>
      v;
  const Json& operator[](const std::string& key) const {
    const auto& obj = *std::get<std::shared_ptr<JsonObject>>(v);
    auto it = obj.find(key);
    if (it == obj.end())
      throw std::runtime_error("no key " + key);
    return it->second;
  }
  [[nodiscard]] double num() const { return std::get<double>(v); }
  [[nodiscard]] bool is_null() const { return std::holds_alternative<std::nullptr_t>(v); }
};
class JsonReader {
 public:
  explicit JsonReader(const std::string& s) : s_(s) {}
  Json parse() {
    Json j = value();
    ws();
    if (i_ != s_.size())
      throw std::runtime_error("trailing text");
    return j;
  }

 private:
  void ws() {
    while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_])))
      ++i_;
  }
  void expect(char c) {
    ws();
    if (i_ >= s_.size() || s_[i_] != c)
      throw std::runtime_error(std::string("expected ") + c + " at " + std::to_string(i_));
    ++i_;
  }
  std::string str() {
    expect('"');
    std::string out;
    while (i_ < s_.size() && s_[i_] != '"') {
      if (s_[i_] == '\\')
        ++i_;
      out += s_[i_++];
    }
    expect('"');
    return out;
  }
  Json value() {
    ws();
    if (i_ >= s_.size())
      throw std::runtime_error("end of text");
    const char c = s_[i_];
    if (c == '{') {
      ++i_;
      auto obj = std::make_shared<JsonObject>();
      ws();
      if (s_[i_] == '}') {
        ++i_;
        return Json{obj};
      }
      while (true) {
        std::string key = str();
        expect(':');
        (*obj)[key] = value();
        ws();
        if (s_[i_] == ',') {
          ++i_;
          continue;
        }
        expect('}');
        return Json{obj};
      }
    }
    if (c == '[') {
      ++i_;
      auto arr = std::make_shared<JsonArray>();
      ws();
      if (s_[i_] == ']') {
        ++i_;
        return Json{arr};
      }
      while (true) {
        arr->push_back(value());
        ws();
        if (s_[i_] == ',') {
          ++i_;
          continue;
        }
        expect(']');
        return Json{arr};
      }
    }
    if (c == '"')
      return Json{str()};
    if (s_.compare(i_, 4, "null") == 0) {
      i_ += 4;
      return Json{nullptr};
    }
    if (s_.compare(i_, 4, "true") == 0) {
      i_ += 4;
      return Json{true};
    }
    if (s_.compare(i_, 5, "false") == 0) {
      i_ += 5;
      return Json{false};
    }
    std::size_t used = 0;
    const double d = std::stod(s_.substr(i_), &used);
    i_ += used;
    return Json{d};
  }
  const std::string& s_;
  std::size_t i_ = 0;
};

#define SKIP_WITHOUT_DATA()    \
  if (!fs::exists(kReference)) \
  GTEST_SKIP() << "real data folder " << kReference.parent_path() << " is absent"

TEST(EvalCli, GivenReferenceAgainstItselfWhenRunThenTableShowsZeroErrors) {
  SKIP_WITHOUT_DATA();
  const Outcome o = run(kReference.string() + " --reference " + kReference.string());
  ASSERT_EQ(o.exit_code, 0) << o.err;
  EXPECT_NE(o.out.find("360 solutions / 360 expected at 1.000 s: availability 100.00 %"),
            std::string::npos)
      << o.out;
  EXPECT_NE(o.out.find("fix 348 (96.67 %) float 12 (3.33 %)"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("  rms       0.0000    0.0000    0.0000    0.0000    0.0000    0.0000"),
            std::string::npos)
      << o.out;
  EXPECT_NE(o.out.find("wrong fixes        0"), std::string::npos);
  EXPECT_NE(o.out.find("360 matched (tolerance 1.000 ms), 0 solutions without a reference epoch"),
            std::string::npos)
      << o.out;
}

TEST(EvalCli, GivenWrittenPosWithKnownOffsetWhenRunWithJsonThenFiguresParseBack) {
  SKIP_WITHOUT_DATA();
  Result<gici::solution::PosFile> ref = gici::solution::read_pos_file(kReference.string());
  ASSERT_TRUE(ref.ok()) << ref.error().message();
  // Every epoch moved 0.300 m east and 0.400 m up; lat/lon/height with calendar time,
  // so the reader's other layout is exercised too.
  std::vector<gici::NavSolution> moved = ref->solutions;
  for (gici::NavSolution& s : moved) {
    const gici::Geodetic g = gici::ecef_to_geodetic(s.position_ecef_m);
    s.position_ecef_m += gici::enu_to_ecef_vector(Eigen::Vector3d(0.3, 0.0, 0.4), g);
  }
  const fs::path dir = fs::temp_directory_path() / ("gici_eval_json_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const fs::path path = dir / "moved.pos";
  {
    gici::solution::PosFormat format;  // llh, calendar
    Result<std::string> text = gici::solution::format_pos(ref->header, format, moved);
    ASSERT_TRUE(text.ok());
    std::ofstream(path) << *text;
  }
  const Outcome o = run(path.string() + " --reference " + kReference.string() +
                        " --json --quality-filter 1 --skip-first 10");
  fs::remove_all(dir);
  ASSERT_EQ(o.exit_code, 0) << o.err;
  Json j;
  ASSERT_NO_THROW(j = JsonReader(o.out).parse()) << o.out;
  // Epochs 10..359 are evaluated (350); the fixed count is the file's own.
  EXPECT_EQ(j["epochs"]["skipped"].num(), 10);
  EXPECT_EQ(j["epochs"]["solutions"].num(), 350);
  EXPECT_EQ(j["epochs"]["expected"].num(), 350);
  EXPECT_EQ(j["epochs"]["availability"].num(), 1.0);
  EXPECT_EQ(j["matching"]["matched"].num(), 350);
  const double fixed = j["quality_counts"]["fix"].num();
  EXPECT_EQ(j["errors_m"]["count"].num(), fixed);
  EXPECT_EQ(j["fix_rate"].num(), fixed / 350.0);
  // 0.3 m east and 0.4 m up within the printed precision of lat/lon/height (1e-9 deg, 0.1 mm).
  EXPECT_NEAR(j["errors_m"]["mean"]["e"].num(), 0.3, 1e-4);
  EXPECT_NEAR(j["errors_m"]["mean"]["n"].num(), 0.0, 1e-4);
  EXPECT_NEAR(j["errors_m"]["mean"]["u"].num(), 0.4, 1e-4);
  EXPECT_NEAR(j["errors_m"]["rms"]["h"].num(), 0.3, 1e-4);
  EXPECT_NEAR(j["errors_m"]["rms"]["v"].num(), 0.4, 1e-4);
  EXPECT_NEAR(j["errors_m"]["rms"]["3d"].num(), 0.5, 1e-4);
  EXPECT_NEAR(j["errors_m"]["max"]["3d"].num(), 0.5, 2e-4);
  EXPECT_NEAR(j["errors_m"]["p95"]["3d"].num(), 0.5, 2e-4);
  // Every fixed epoch is 0.5 m off: all are wrong fixes.
  EXPECT_EQ(j["wrong_fixes"].num(), fixed);
  EXPECT_EQ(j["wrong_fix_threshold_m"].num(), 0.2);
  EXPECT_FALSE(j["time_to_first_fix_s"].is_null());
}

TEST(EvalCli, GivenBadUsageThenExitTwoAndRuntimeFailuresExitOne) {
  SKIP_WITHOUT_DATA();
  const std::string ref = kReference.string();
  Outcome o = run(ref);  // no truth
  EXPECT_EQ(o.exit_code, 2);
  EXPECT_NE(o.err.find("--truth X,Y,Z or --reference"), std::string::npos) << o.err;
  o = run(ref + " --truth 1,2,3 --reference " + ref);
  EXPECT_EQ(o.exit_code, 2) << o.err;
  o = run(ref + " --reference " + ref + " --quality-filter 9");
  EXPECT_EQ(o.exit_code, 2);
  EXPECT_NE(o.err.find("quality '9'"), std::string::npos) << o.err;
  o = run(ref + " --truth 1,2");
  EXPECT_EQ(o.exit_code, 2);
  o = run(ref + " --reference " + ref + " --skip-first -3");
  EXPECT_EQ(o.exit_code, 2);
  o = run(ref + " --bogus");
  EXPECT_EQ(o.exit_code, 2);
  o = run("/nonexistent/sol.pos --reference " + ref);
  EXPECT_EQ(o.exit_code, 1);
  EXPECT_NE(o.err.find("/nonexistent/sol.pos"), std::string::npos) << o.err;
  o = run(ref + " --reference " + ref + " --skip-first 100000");
  EXPECT_EQ(o.exit_code, 1);
  EXPECT_NE(o.err.find("no solution epochs after skipping"), std::string::npos) << o.err;
  o = run("--help");
  EXPECT_EQ(o.exit_code, 0);
  for (const char* option :
       {"--truth", "--reference", "--json", "--plot", "--quality-filter", "--skip-first",
        "--match-tolerance", "--wrong-fix-threshold", "--interval", "SOLUTION.pos"})
    EXPECT_NE(o.out.find(option), std::string::npos) << option;
}

TEST(EvalCli, GivenStaticTruthWhenRunThenErrorsAgainstThePoint) {
  SKIP_WITHOUT_DATA();
  // The base station coordinates are 5.3 km from the rover: the table must say so.
  const Outcome o = run(kReference.string() + " --truth -3959400.631,3385704.533,3667523.111");
  ASSERT_EQ(o.exit_code, 0) << o.err;
  EXPECT_NE(o.out.find("against point -3959400.631,3385704.533,3667523.111"), std::string::npos);
  const std::size_t rms = o.out.find("  rms ");
  ASSERT_NE(rms, std::string::npos);
  std::istringstream line(o.out.substr(rms + 6));
  double e, n, u, h, v, d3;
  line >> e >> n >> u >> h >> v >> d3;
  EXPECT_GT(d3, 5000.0);
  EXPECT_LT(d3, 5600.0);
}

TEST(EvalCli, GivenPlotOptionWhenMatplotlibPresentThenPngWritten) {
  SKIP_WITHOUT_DATA();
  bool have = false;
  for (const char* py : {"/usr/bin/python3", "python3"}) {
    if (std::system((std::string(py) + " -c 'import matplotlib' >/dev/null 2>&1").c_str()) == 0)
      have = true;
  }
  const fs::path png =
      fs::temp_directory_path() / ("gici_eval_" + std::to_string(getpid()) + ".png");
  const Outcome o =
      run(kReference.string() + " --reference " + kReference.string() + " --plot " + png.string());
  if (!have) {
    EXPECT_EQ(o.exit_code, 1);
    EXPECT_NE(o.err.find("python3-matplotlib"), std::string::npos) << o.err;
    GTEST_SKIP() << "no python3 with matplotlib: checked the message only";
  }
  ASSERT_EQ(o.exit_code, 0) << o.err;
  std::ifstream in(png, std::ios::binary);
  char magic[8] = {};
  in.read(magic, 8);
  EXPECT_EQ(std::string(magic + 1, 3), "PNG");
  EXPECT_GT(fs::file_size(png), 10000u);
  fs::remove(png);
}

}  // namespace
