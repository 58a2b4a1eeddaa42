// gici-eval: accuracy, availability and ambiguity-fix figures of a solution
// file against a fixed truth point or a reference trajectory.
//
// Exit status: 0 success, 1 runtime failure (unreadable file, no epochs,
// plotting failed), 2 usage error.
#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "gici/eval/evaluate.hpp"
#include "gici/solution/pos_file.hpp"

extern char** environ;

namespace {

namespace fs = std::filesystem;

constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;
constexpr int kExitUsage = 2;

// Runs argv[0] with arguments (no shell); returns its exit status or -1.
int run(const std::vector<std::string>& args, bool quiet) {
  std::vector<char*> argv;
  for (const std::string& a : args)
    argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  if (quiet) {
    posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, "/dev/null", O_WRONLY, 0);
  }
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0)
    return -1;
  int status = 0;
  if (waitpid(pid, &status, 0) < 0 || !WIFEXITED(status))
    return -1;
  return WEXITSTATUS(status);
}

// A Python interpreter with matplotlib: $GICI_PYTHON, /usr/bin/python3, python3.
std::string find_python(std::vector<std::string>& tried) {
  std::vector<std::string> candidates;
  if (const char* env = std::getenv("GICI_PYTHON"))
    candidates.emplace_back(env);
  candidates.emplace_back("/usr/bin/python3");
  candidates.emplace_back("python3");
  for (const std::string& py : candidates) {
    tried.push_back(py);
    if (run({py, "-c", "import matplotlib"}, true) == 0)
      return py;
  }
  return {};
}

// The plotting script: $GICI_EVAL_PLOT_SCRIPT, beside the executable, or the source tree.
std::string find_plot_script(const char* argv0) {
  if (const char* env = std::getenv("GICI_EVAL_PLOT_SCRIPT"))
    return env;
  std::error_code ec;
  const fs::path self = fs::canonical(fs::path("/proc/self/exe"), ec);
  if (!ec && fs::exists(self.parent_path() / "plot_errors.py"))
    return (self.parent_path() / "plot_errors.py").string();
  (void)argv0;
  return GICI_EVAL_PLOT_SCRIPT;
}

int plot(const gici::eval::Evaluation& e, const std::string& png, const std::string& title,
         const char* argv0) {
  std::vector<std::string> tried;
  const std::string python = find_python(tried);
  if (python.empty()) {
    std::string list;
    for (const std::string& t : tried)
      list += (list.empty() ? "" : ", ") + t;
    std::cerr << "gici-eval: --plot needs python3 with matplotlib (Debian package "
                 "python3-matplotlib); none found (tried "
              << list << ")\n";
    return kExitFailure;
  }
  const std::string script = find_plot_script(argv0);
  if (!fs::exists(script)) {
    std::cerr << "gici-eval: plotting script " << script << " not found\n";
    return kExitFailure;
  }
  char dir_template[] = "/tmp/gici-eval-XXXXXX";
  if (mkdtemp(dir_template) == nullptr) {
    std::cerr << "gici-eval: cannot create a temporary folder for the plot data\n";
    return kExitFailure;
  }
  const fs::path csv = fs::path(dir_template) / "errors.csv";
  {
    std::ofstream out(csv);
    out << gici::eval::format_error_csv(e);
    if (!out) {
      std::cerr << "gici-eval: cannot write " << csv << "\n";
      fs::remove_all(dir_template);
      return kExitFailure;
    }
  }
  const int rc = run({python, script, csv.string(), png, title}, false);
  fs::remove_all(dir_template);
  if (rc != 0) {
    std::cerr << "gici-eval: " << python << " " << script << " failed (exit " << rc
              << "); no plot written\n";
    return kExitFailure;
  }
  return kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "gici-eval: accuracy of a navigation solution (RTKLIB .pos, lat/lon/height or ECEF, "
      "calendar or week/TOW time) against a fixed truth point or a reference .pos matched by "
      "time. Prints E/N/U mean (bias) and RMS; horizontal, vertical and 3D RMS, 95th percentile "
      "(nearest rank) and maximum; availability (solutions / epochs expected from the interval); "
      "fix rate; time to first fix; wrong fixes (fixed epochs with 3D error above the "
      "threshold). Errors are east/north/up at the truth point. Exit status: 0 ok, 1 runtime "
      "failure, 2 usage error.",
      "gici-eval"};
  std::string solution_path;
  std::string truth_text;
  std::string reference_path;
  bool json = false;
  std::string plot_path;
  std::string quality_text;
  double skip_first_s = 0.0;
  double tolerance_s = 0.001;
  double wrong_fix_m = 0.2;
  double interval_s = 0.0;
  double hold_s = 600.0;
  app.add_option("solution", solution_path, "solution file (.pos) to evaluate")
      ->required()
      ->type_name("SOLUTION.pos");
  auto* truth =
      app.add_option("--truth", truth_text, "fixed truth position, ECEF metres (static receiver)")
          ->type_name("X,Y,Z");
  auto* reference =
      app.add_option("--reference", reference_path,
                     "reference trajectory (.pos); epochs matched by time within the tolerance")
          ->type_name("REF.pos");
  truth->excludes(reference);
  reference->excludes(truth);
  app.add_flag("--json", json, "print the figures as JSON instead of a table");
  app.add_option("--plot", plot_path,
                 "write E/N/U error versus time (coloured by quality) and a horizontal scatter "
                 "to a PNG (needs python3 with matplotlib)")
      ->type_name("out.png");
  app.add_option("--quality-filter", quality_text,
                 "error figures over these qualities only (comma-separated Q numbers: 1 fix, "
                 "2 float, 3 sbas, 4 dgps, 5 single, 6 ppp, 7 dead reckoning); availability, "
                 "fix rate and wrong fixes always count every solution")
      ->type_name("Q[,Q...]");
  app.add_option("--skip-first", skip_first_s,
                 "leave out solutions in the first SECONDS after the first epoch (convergence)")
      ->type_name("SECONDS")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--match-tolerance", tolerance_s,
                 "largest time difference of matched reference epochs, seconds")
      ->type_name("SECONDS")
      ->default_str("0.001")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--wrong-fix-threshold", wrong_fix_m,
                 "3D error above which a fixed epoch counts as a wrong fix, metres")
      ->type_name("METRES")
      ->default_str("0.2")
      ->check(CLI::PositiveNumber);
  app.add_option("--interval", interval_s,
                 "expected solution interval, seconds (default: the median spacing)")
      ->type_name("SECONDS")
      ->check(CLI::PositiveNumber);
  app.add_option("--convergence-hold", hold_s,
                 "PPP 'reached' figures: the horizontal error must stay below 10 cm / 5 cm for "
                 "this many SECONDS from the epoch reported")
      ->type_name("SECONDS")
      ->default_str("600")
      ->check(CLI::PositiveNumber);
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitUsage;
  }
  if (truth_text.empty() && reference_path.empty()) {
    std::cerr << "gici-eval: give --truth X,Y,Z or --reference REF.pos (see --help)\n";
    return kExitUsage;
  }

  gici::eval::EvalOptions options;
  if (!truth_text.empty()) {
    gici::Result<Eigen::Vector3d> t = gici::eval::parse_xyz(truth_text);
    if (!t.ok()) {
      std::cerr << "gici-eval: --truth: " << t.error().message() << "\n";
      return kExitUsage;
    }
    options.truth_ecef_m = *t;
  }
  if (!quality_text.empty()) {
    gici::Result<std::vector<gici::SolutionQuality>> q =
        gici::eval::parse_quality_list(quality_text);
    if (!q.ok()) {
      std::cerr << "gici-eval: --quality-filter: " << q.error().message() << "\n";
      return kExitUsage;
    }
    options.quality_filter = *q;
  }
  options.skip_first = gici::Duration::from_seconds(skip_first_s);
  options.match_tolerance = gici::Duration::from_seconds(tolerance_s);
  options.wrong_fix_threshold_m = wrong_fix_m;
  if (interval_s > 0.0)
    options.interval = gici::Duration::from_seconds(interval_s);
  options.convergence_hold = gici::Duration::from_seconds(hold_s);

  gici::Result<gici::solution::PosFile> solution = gici::solution::read_pos_file(solution_path);
  if (!solution.ok()) {
    std::cerr << "gici-eval: " << solution.error().message() << "\n";
    return kExitFailure;
  }
  std::optional<gici::solution::PosFile> ref;
  if (!reference_path.empty()) {
    gici::Result<gici::solution::PosFile> r = gici::solution::read_pos_file(reference_path);
    if (!r.ok()) {
      std::cerr << "gici-eval: " << r.error().message() << "\n";
      return kExitFailure;
    }
    ref = std::move(*r);
    if (ref->solutions.empty()) {
      std::cerr << "gici-eval: " << reference_path << ": no epochs\n";
      return kExitFailure;
    }
    options.reference = ref->solutions;
  }
  gici::Result<gici::eval::Evaluation> e = gici::eval::evaluate(solution->solutions, options);
  if (!e.ok()) {
    std::cerr << "gici-eval: " << solution_path << ": " << e.error().message() << "\n";
    return kExitFailure;
  }
  const std::string truth_name = ref ? reference_path : "point " + truth_text;
  const std::string title = "gici-eval: " + solution_path + " against " + truth_name;
  if (json)
    std::cout << gici::eval::format_json(*e, options, solution_path, truth_name);
  else
    std::cout << gici::eval::format_table(*e, options, title);
  std::cout.flush();
  if (!plot_path.empty()) {
    const int rc = plot(*e, plot_path,
                        fs::path(solution_path).filename().string() + " against " +
                            fs::path(truth_name).filename().string(),
                        argv[0]);
    if (rc != kExitOk)
      return rc;
    if (!json)
      std::cout << "plot               " << plot_path << "\n";
  }
  return kExitOk;
}
