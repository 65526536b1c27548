// A run's report (DESIGN §7): report.json and report.md, laid out as the paper's tables, built
// from the stages' own JSON (race*/report.json for Table 2; single*/report.json for Table 1 when
// that stage ran), never typed by hand. One run, or several runs of one config with different
// run seeds: then every row shows each seed's Δ and whether its sign holds across the seeds
// (a row counts only if it does), and the paired t-test over the ego variants of all the runs
// pooled (each run's variants are an independent draw of egos: n = variants x runs).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace gtos::report {

// The paper's Table 2 (Zheng et al. 2024): the GT ego's win-rate gain over the non-GT ego, seen
// and unseen map, per opponent kind.
nlohmann::json PaperTable2();

// The report of one run directory: its race stage's tracks (seen first) and, when present, its
// single-agent table. Throws gtos::Error naming the file when a stage report is malformed;
// a run without race reports has an empty Table 2.
nlohmann::json RunReport(const std::filesystem::path& run_dir);

// Table 2 (and Table 1) of one or more runs as Markdown: per opponent kind and map, GT and non-GT
// win rates as mean ± SD over ego variants, Δμ with its 95 % CI, the paired t-test over variants,
// how often θ and the outcome differ, and the paper's Δ beside; with several runs, each run's Δ (p)
// and whether the sign holds across them. `decisions`: which cut of the races (0: the race's own).
// `with_table1`: append each run's Table 1 (when its single stage ran).
std::string Markdown(const std::vector<nlohmann::json>& runs, int decisions = 0, bool with_table1 = true);
nlohmann::json Summary(const std::vector<nlohmann::json>& runs, int decisions = 0);

// One line per run (runs of different configs): its settings (units, F⁻¹ set, features, start,
// segment length), the mean Δμ over its Table 2 rows, how many are positive and p < 0.05, how
// often the outcome differs, and the regret model's held-out agreement against its baselines.
std::string CompareMarkdown(const std::vector<nlohmann::json>& runs, int decisions = 0);

// A run's regret-model section (held-out agreement and regret given up against the per-action
// constant and uniform random; how training ended) and its stage wall times, as Markdown ("" when
// the run has none).
std::string ModelMarkdown(const nlohmann::json& run);
std::string StagesMarkdown(const nlohmann::json& run);
// How often the GT ego took each action, per opponent kind and map ("" without race reports).
std::string DecisionsMarkdown(const nlohmann::json& run);

// Writes run_dir/report.json and run_dir/report.md (atomically) for one run.
void WriteRunReport(const std::filesystem::path& run_dir);

}  // namespace gtos::report
