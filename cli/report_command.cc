// `gtos report RUN_DIR [RUN_DIR...]`: the paper's Table 2 (and Table 1) of one run, or of several
// runs of one config with different run seeds (each seed's Δ and whether its sign holds across
// them), as Markdown on stdout, from the runs' own report files (common/report/tables.h). Tables
// in the READMEs are pasted from this command, never typed.
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "common/core/error.h"
#include "common/report/tables.h"
#include "cli/commands.h"

namespace gtos::cli {
namespace {

struct ReportArgs {
  std::vector<std::string> runs;
  int decisions = 0;
  bool json = false, write = false, compare = false;
};

int RunReport(const ReportArgs& a) {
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
