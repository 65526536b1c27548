// The stage table: every stage the coordinator can run, in the default order — each stage's
// declaration (common/config/stage.h: name, summary, config section, ...) with its Run
// (coordinator/stage.h: GTOS_STAGE_RUN). A new stage is its own files plus two CMake lines
// (docs/stages.md#adding-a-stage); this file names none.
#pragma once

#include <string>
#include <vector>

#include "common/config/stage.h"
#include "coordinator/stage.h"

namespace gtos::coord {

struct Stage {
  const config::Stage* declared = nullptr;  // name, summary, section, kinds, report
  StageRun run;
  const std::string& name() const { return declared->name; }
};

// Runs one stage, records its wall time in RUN_DIR/stage_times.json and, after a stage that
// updates the report (the race and single stages: Stage::updates_report), rewrites
// RUN_DIR/report.md and report.json.
void RunStage(const Stage& stage, const StageContext& c);

// In the default order (the order `--stages` runs them in is the order given). Throws
// gtos::Error when a declared stage has no Run linked or a Run has no declaration.
const std::vector<Stage>& Stages();
// "synthesize,enumerate,train,race,single": every stage, in the default order.
std::string DefaultStages();
// The stages of a comma-separated list, in its order; throws gtos::Error naming an unknown one.
std::vector<const Stage*> ParseStages(const std::string& list);

}  // namespace gtos::coord
