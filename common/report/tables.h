// A run's report (docs/stages.md#the-report): report.json and report.md, built from the stages' own
// outputs, never
// typed by hand. Each stage says what it shows (common/config/stage.h: Stage::report, in its file
// in common/stages/): what it reads from the run directory, its tables (the paper's, laid out as
// the paper's), its summary entries, its line in a comparison of configs and its further sections;
// this file puts them together in the stages' order and adds the stage wall times. One run, or
// several runs of one config with different run seeds (the stages' tables then pool or compare
// them; the race stage's Table 2 shows each seed's Δ and whether its sign holds).
#pragma once

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace gtos::report {

// The report of one run directory: its seed, track and objective (config.yaml), then what each
// stage reads from its outputs (a stage that did not run adds nothing), and the stage wall times.
// Throws gtos::Error naming the file when a stage report is malformed.
nlohmann::json RunReport(const std::filesystem::path& run_dir);

// Every stage's tables of one or more runs as Markdown, in the stages' order (Table 2, Table 1).
// `decisions`: which cut of the races (0: the race's own).
std::string Markdown(const std::vector<nlohmann::json>& runs, int decisions = 0);
// Every stage's summary entries of those runs (report.json's top level: "table2", ...).
nlohmann::json Summary(const std::vector<nlohmann::json>& runs, int decisions = 0);
// One line per run of different configs, from every stage that compares runs.
std::string CompareMarkdown(const std::vector<nlohmann::json>& runs, int decisions = 0);

// The run's stage wall times (stage_times.json) as Markdown ("" when the run has none).
std::string StagesMarkdown(const nlohmann::json& run);

// Writes run_dir/report.json and run_dir/report.md (atomically) for one run: the stages' tables,
// their further sections, the stage wall times.
void WriteRunReport(const std::filesystem::path& run_dir);

}  // namespace gtos::report
