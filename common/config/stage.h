// The stage registry: what every role knows of every stage of the pipeline.
//
// A stage is one unit. Its common part is one file pair in common/stages/ (<name>.h, <name>.cc)
// that declares, with GTOS_STAGE(<name>) { ... }, its name, its place in the pipeline, its config
// section (the typed struct and its Visit function, section.h), its cross-section checks and
// memory estimate, its seed stream, its task kinds with the role that runs each, and its report
// section (what report.md / report.json show for it). The rest of the unit is the code those
// declarations point at by name: the task kinds' worker side (common/tasks/<kind>_task.cc,
// registered with GTOS_TASK_KINDS, common/tasks/register.h) and the coordinator's
// Run(const StageContext&) (coordinator/<name>_stage.cc, GTOS_STAGE_RUN, coordinator/stage.h).
//
// How the units are found: no static constructors. CMake writes the list: one gtos_stage() line
// per stage in common/CMakeLists.txt (its common part and task kinds) and one gtos_stage_run()
// line in coordinator/CMakeLists.txt (its Run); cmake/GtosStage.cmake generates from them a
// source per library that calls each unit's registration function in the order of the lines
// (docs/stages.md says why this and not self-registering statics). The order of the gtos_stage()
// lines is the pipeline's default order.
//
// Every role links every stage's common part (each one reads whole run configs, which hold
// every section), so the common part stays light: config, statistics, JSON; no planner, no
// simulator, no transport.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <typeindex>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/config/run_config.h"

namespace gtos::config {

class Section;  // section.h

// What a stage declares as its section: the struct's type and how to make a default value
// (section.h: Visited<T>(name, visit) for a struct with a Visit function).
struct SectionType {
  std::type_index type = typeid(void);
  std::function<std::unique_ptr<Section>()> make;
};

// A task kind of the stage and the role whose processes take its tasks.
struct StageKind {
  std::string kind;  // "race.h2h"
  std::string role;  // "worker" | "trainer"
};

// What report.json and report.md show for a stage. `run` is one run's object of report.json
// ("run"): the run directory, seed, track and objective, then what each stage's collect adds.
// Every hook is optional; a stage with no outputs of its own in the report leaves them empty.
struct StageReport {
  // Reads the stage's outputs under run_dir into `run` (config: the run's config.yaml, null when
  // it has none). Throws gtos::Error naming the file when one is malformed.
  std::function<void(const std::filesystem::path& run_dir, const RunConfig* config, nlohmann::json& run)> collect;
  // The stage's tables over one or several runs (Markdown; `gtos report` and the top of
  // report.md); decisions: which cut of the races (0: the race's own).
  std::function<std::string(const std::vector<nlohmann::json>& runs, int decisions)> tables;
  // Its entries of report.json's top level over those runs (and `gtos report --json`).
  std::function<void(const std::vector<nlohmann::json>& runs, int decisions, nlohmann::json& out)> summary;
  // One line per run of different configs (`gtos report --compare`).
  std::function<std::string(const std::vector<nlohmann::json>& runs, int decisions)> compare;
  // report.md's sections of one run after all stages' tables; may add entries to report.json.
  std::function<std::string(const nlohmann::json& run, nlohmann::json& report)> details;
};

// Peak memory of a stage for a config (bytes) and, for the refusal, which keys to lower.
struct MemoryNeed {
  double bytes = 0.0;
  std::string keys;
};

struct Stage {
  std::string name;     // --stages, stage_times.json, the config section's name
  std::string summary;  // one line for --help
  // The config section (section.h: Visited<T>(name, visit)); no make: none.
  SectionType section;
  // Written after every other section in the canonical YAML (the train section: that is where
  // canonical files have always had it, and every run's id hashes those bytes).
  bool section_last = false;
  // Checks between this section and others, after every section's ranges (RunConfig::Validate
  // and ParseConfig); throws gtos::Error("<where>: <section>.<key> ...").
  std::function<void(const RunConfig& config, const std::string& where)> check;
  // Peak memory for a config, checked against MemoryBudgetBytes() with every config.
  std::function<MemoryNeed(const RunConfig& config)> memory;
  // The stage's random stream: its draws derive from DeriveSeed(run.seed, seed_stream)
  // (seeds.h). 0: the stage draws nothing. Unique across stages; part of its outputs' identity.
  std::uint64_t seed_stream = 0;
  std::vector<StageKind> kinds;
  StageReport report;
  // report.md / report.json are rewritten after the stage ran (the stages whose outputs are
  // tables of the paper).
  bool updates_report = false;
};

// Every linked stage, in the pipeline's default order. The first call builds the list and checks
// it (unique names, seed streams and kinds); throws gtos::Error on a clash.
const std::vector<Stage>& Stages();
// Null when no stage has that name.
const Stage* FindStage(const std::string& name);
// "synthesize,enumerate,train,race,single": every stage's name in the default order.
std::string StageNames();
// The stage that declares a task kind (null: none).
const Stage* StageOfKind(const std::string& kind);

}  // namespace gtos::config

// Declares a stage's common part: GTOS_STAGE(race) { config::Stage s; ...; return s; } at file
// scope of common/stages/race.cc. The generated list (cmake/GtosStage.cmake) calls it.
#define GTOS_STAGE(name)                           \
  namespace gtos::config {                         \
  Stage GtosDeclareStage_##name();                 \
  }                                                \
  ::gtos::config::Stage gtos::config::GtosDeclareStage_##name()
