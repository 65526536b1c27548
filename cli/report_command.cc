// `gtos report RUN_DIR [RUN_DIR...]`: the paper's Table 2 (and Table 1) of one run, or of several
// runs of one config with different run seeds (each seed's Δ and whether its sign holds across
// them), as Markdown on stdout, from the runs' own report files (common/report/tables.h). Tables
// in the READMEs are pasted from this command, never typed.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "common/core/error.h"
#include "common/core/file.h"
#include "common/io/sha256.h"
#include "common/report/tables.h"
#include "cli/commands.h"

namespace gtos::cli {
namespace {

struct ReportArgs {
  std::vector<std::string> runs;
  int decisions = 0;
  bool json = false, write = false, compare = false;
};

namespace fs = std::filesystem;

// What makes a run the run it is, whatever its path is spelled like: its config (config.sha256)
// and the races it holds (every race*/games.csv). Two directories with the same identity hold
// the same games, so pooling them would count every game twice.
std::string RunIdentity(const fs::path& dir) {
  std::error_code ec;
  std::string id;
  if (fs::is_regular_file(dir / "config.sha256", ec)) id += ReadRegularFile(dir / "config.sha256", "config hash", 4096);
  std::vector<std::string> games;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string name = e.path().filename().string();
    if ((name == "race" || name.rfind("race_", 0) == 0) && fs::is_regular_file(e.path() / "games.csv", ec)) {
      games.push_back(name + " " + io::Sha256File(e.path() / "games.csv"));
    }
  }
  std::sort(games.begin(), games.end());
  for (const std::string& g : games) id += "\n" + g;
  return io::Sha256Hex(id);
}

// Each run counts once: the same directory given twice (however spelled: a trailing '/', '..',
// a symlink) or a copy of a run is refused with one line.
void RefuseRepeatedRuns(const std::vector<std::string>& runs) {
  std::vector<std::pair<fs::path, std::string>> seen;  // (canonical path, identity)
  for (std::size_t i = 0; i < runs.size(); ++i) {
    std::error_code ec;
    fs::path canon = fs::weakly_canonical(fs::absolute(runs[i]), ec);
    if (ec) canon = fs::absolute(runs[i]).lexically_normal();
    const std::string identity = RunIdentity(runs[i]);
    for (std::size_t j = 0; j < seen.size(); ++j) {
      if (seen[j].first == canon) {
        throw Error(runs[i] + ": the same run directory as " + runs[j] + " (given twice; each run counts once)");
      }
      if (seen[j].second == identity) {
        throw Error(runs[i] + ": the same run as " + runs[j] + " (the same config and the same races: a copy of it? " +
                    "each run counts once)");
      }
    }
    seen.emplace_back(canon, identity);
  }
}

int RunReport(const ReportArgs& a) {
  RefuseRepeatedRuns(a.runs);
  std::vector<nlohmann::json> runs;
  for (const std::string& r : a.runs) {
    if (a.write) report::WriteRunReport(r);
    runs.push_back(report::RunReport(r));
    if (runs.back()["race_tracks"].empty()) {
      throw Error(r + ": no race*/report.json (run the race stage first: --stages race)");
    }
  }
  if (a.compare) {
    std::printf("%s", report::CompareMarkdown(runs, a.decisions).c_str());
  } else if (a.json) {
    std::printf("%s\n", report::Summary(runs, a.decisions).dump(2).c_str());
  } else {
    std::printf("%s", report::Markdown(runs, a.decisions).c_str());
  }
  return 0;
}

}  // namespace

std::function<int()> RegisterReport(CLI::App* app) {
  auto a = std::make_shared<ReportArgs>();
  app->add_option("runs", a->runs, "Run directories (several: runs of one config with different run.seed)")
      ->required()
      ->check(CLI::ExistingDirectory);
  app->add_option("--decisions", a->decisions,
                  "Cut the races after this many decisions (0: the race's own; the offline tree's m - 1 is reported too)")
      ->capture_default_str()
      ->check(CLI::Range(0, 6));
  app->add_flag("--json", a->json, "Print the tables as JSON instead of Markdown");
  app->add_flag("--compare", a->compare, "Runs of different configs: one line each (settings, mean Δ, rows with p < 0.05, "
                "outcome differs, the model's held-out agreement)");
  app->add_flag("--write", a->write, "Also (re)write each run's report.md and report.json");
  return [a] { return RunReport(*a); };
}

}  // namespace gtos::cli
