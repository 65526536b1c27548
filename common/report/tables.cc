#include "common/report/tables.h"

#include <cmath>
#include <cstdio>

#include "common/config/run_config.h"
#include "common/config/stage.h"
#include "common/core/error.h"
#include "common/io/atomic_file.h"
#include "common/stages/report_text.h"

namespace gtos::report {
namespace fs = std::filesystem;
using nlohmann::json;
using stages::Fmt;
using stages::Num;
using stages::ReadJson;

json RunReport(const fs::path& run_dir) {
  std::error_code ec;
  if (!fs::is_directory(run_dir, ec)) throw Error(run_dir.string() + ": not a run directory");
  json r = {{"run_dir", fs::absolute(run_dir).lexically_normal().string()}};
  const fs::path cfg = run_dir / "config.yaml";
  std::unique_ptr<config::RunConfig> c;
  if (fs::is_regular_file(cfg, ec)) {
    c = std::make_unique<config::RunConfig>(config::LoadConfig(cfg));
    r["seed"] = c->run.seed;
    r["track"] = c->run.track;
    r["objective"] = {{"units", c->objective.units}, {"inverse_over", c->objective.inverse_over}};
  }
  for (const config::Stage& stage : config::Stages()) {
    if (stage.report.collect) stage.report.collect(run_dir, c.get(), r);
  }
  const fs::path times = run_dir / "stage_times.json";
  if (fs::is_regular_file(times, ec)) r["stage_times"] = ReadJson(times);
  return r;
}

json Summary(const std::vector<json>& runs, int decisions) {
  json out = json::object();
  for (const config::Stage& stage : config::Stages()) {
    if (stage.report.summary) stage.report.summary(runs, decisions, out);
  }
  return out;
}

std::string Markdown(const std::vector<json>& runs, int decisions) {
  std::string md;
  for (const config::Stage& stage : config::Stages()) {
    if (stage.report.tables) md += stage.report.tables(runs, decisions);
  }
  return md;
}

std::string CompareMarkdown(const std::vector<json>& runs, int decisions) {
  std::string md;
  for (const config::Stage& stage : config::Stages()) {
    if (stage.report.compare) md += stage.report.compare(runs, decisions);
  }
  return md;
}

std::string StagesMarkdown(const json& run) {
  if (!run.contains("stage_times") || !run["stage_times"].is_object()) return "";
  std::string md = "\n### Stages (wall time of each stage's last call)\n\n| stage | wall (s) | executor | workers |\n|---|---|---|---|\n";
  double total = 0.0;
  for (const config::Stage& stage : config::Stages()) {
    const std::string& name = stage.name;
    const json& t = run["stage_times"].value(name, json());
    if (!t.is_object()) continue;
    total += std::isfinite(Num(t, "wall_s")) ? Num(t, "wall_s") : 0.0;
    md += "| " + name + " | " + Fmt("%.1f", Num(t, "wall_s")) + " | " +
          (t.contains("executor") && t["executor"].is_string() ? t["executor"].get<std::string>() : "?") + " | " +
          Fmt("%.0f", Num(t, "workers")) + " |\n";
  }
  md += "| total | " + Fmt("%.1f", total) + " | | |\n";
  return md;
}

void WriteRunReport(const fs::path& run_dir) {
  const json run = RunReport(run_dir);
  json out = Summary({run}, 0);
  out["run"] = run;
  std::string md = "# GTOS run report\n\n" + Markdown({run}, 0);
  for (const config::Stage& stage : config::Stages()) {
    if (stage.report.details) md += stage.report.details(run, out);
  }
  md += StagesMarkdown(run);
  io::WriteJsonAtomic(run_dir / "report.json", out);
  io::WriteFileAtomic(run_dir / "report.md", md);
}

}  // namespace gtos::report
