// Task kind "synthesize.eval" (population synthesis, docs/method.md#population-synthesis): one
// genome × its scenarios.
//   job spec   {"config": the run's canonical YAML, "track_dir": the track's asset folder}
//   payload    EvalTask (tag "ETK1")  →  result EvalResult (tag "ERS1")
// The codecs are exact (integers and the bit patterns of doubles) and strict: a truncated or
// padded record is a gtos::Error, never a silently wrong one.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>

#include "common/config/run_config.h"
#include "common/jobs/job.h"
#include "common/objective/evaluation.h"
#include "common/objective/race_world.h"
#include "common/stages/synthesize.h"

namespace gtos::tasks {

inline constexpr const char* kKindSynthesize = stages::kSynthesizeKind;

// The scenario set's options of a run config (its synthesize section and the stage's stream).
objective::ScenarioOptions ScenarioOptionsOf(const config::RunConfig& config);

// The stage's constant model: the race world and the scenario set; built the same way by the
// coordinator and by every worker of a synthesize job.
struct SynthesisModel {
  SynthesisModel(const config::RunConfig& config, const std::filesystem::path& track_dir,
                 const std::filesystem::path& lut_path);
  SynthesisModel(const SynthesisModel&) = delete;
  SynthesisModel& operator=(const SynthesisModel&) = delete;
  objective::RaceWorld world;
  objective::EvalContext ctx;
};

// The job of one generation: "<run_id>/synthesize/g<generation>", the canonical config and the
// track folder as assets.
jobs::JobSpec SynthesizeJob(const config::RunConfig& config, const std::string& run_id,
                            const std::filesystem::path& track_dir, int generation);

std::string EncodeEvalTask(const objective::EvalTask& t);
objective::EvalTask DecodeEvalTask(std::string_view bytes);
std::string EncodeEvalResult(const objective::EvalResult& r);
objective::EvalResult DecodeEvalResult(std::string_view bytes);

}  // namespace gtos::tasks
