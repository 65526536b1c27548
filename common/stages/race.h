// The race stage's common part (Table 2: the GT ego against the non-GT ego head to head,
// docs/method.md#the-experiments): its config section, seed stream and report section. The stage:
// every start of every
// pairing of an ego variant with an opponent, raced by the game-theoretic ego and by the non-GT
// ego (and a control ego) from the same state, on every map of race.tracks
// (docs/stages.md#race). Its task kind race.h2h (common/tasks/race_task.h) runs on workers; its
// Run is coordinator/race_stage.cc. Its report section is Table 2 laid out as the paper's, the
// GT ego's decisions and the comparison of runs of different configs.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace gtos::config {
struct RunConfig;
}  // namespace gtos::config

namespace gtos::stages {

inline constexpr const char* kRaceKind = "race.h2h";
// Start lines, random opponents, race seeds.
inline constexpr std::uint64_t kRaceSeedStream = 8;

// Head-to-head races of the online agents (docs/method.md#the-experiments, Table 2): for every
// pairing of an ego
// variant (a P_DPP3 point, or P_DPP1 without evaluation subsets) with an opponent, `sides` x
// `lines` starts; each start is raced by the game-theoretic ego (argmax of the model's predicted
// regret) and by the non-GT ego (its start θ kept), against the same opponent from the same
// state. Segments of enumerate.horizon_s / enumerate.segments seconds: the first observes, then
// a decision at each segment boundary.
struct RaceSection {
  int lines = 5;                         // start lines per pairing and side
  int sides = 2;                         // the two start positions of a line, alternated
  // side_by_side (the paper's): both cars on the start line, lateral_m to the left and right of
  // the planner line, the sides swapped between the two starts of a line; staggered: one car
  // enumerate.gap_m behind the other on the line (side 0: the ego behind).
  std::string start = "side_by_side";
  double lateral_m = 0.35;
  // Decisions per race (segments: decisions + 1). 0: enumerate.segments, the paper's 40-s race at
  // m = 4; the outcome after enumerate.segments − 1 decisions (the offline tree's shape) is
  // reported from the same races.
  int decisions = 0;
  // non_gt: a P_DPP4 (or P_DPP2) point kept; random: a θ of P_all; unseen: a planner of another
  // kind — frenet: a Frenet-frame sampling planner that sees the ego (common/planner/
  // frenet_planner.h), pursuit: pure pursuit of the demo's line, blind to the ego.
  std::string opponents = "non_gt,random,unseen";
  std::string unseen = "frenet";
  int max_pairings = 0;                  // 0: all egos x opponents; else the first ones
  // A control arm: a third ego from every start that takes this action at every decision
  // (0 = f_agg + ε, the per-action constant the train stage reports as the best in every run
  // measured; see README), so the GT ego is compared with a trivially moving ego as well as
  // with the one that keeps its policy. -1: no control race.
  int control_action = 0;
  // The tracks raced on (comma-separated names or folders): empty = run.track only; a track
  // other than run.track is an unseen map (outputs in race_<name>/).
  std::string tracks;
  bool operator==(const RaceSection&) const = default;
};

// The opponent kinds of race.opponents in order; throws gtos::Error for an unknown or repeated one.
std::vector<std::string> RaceOpponentKinds(const RaceSection& race);
// The tracks of race.tracks in order (run.track when empty); throws for a repeated one.
std::vector<std::string> RaceTracks(const config::RunConfig& config);
// Decisions per race (race.decisions, or enumerate.segments when 0).
int RaceDecisions(const config::RunConfig& config);

// The report section. `runs`: run objects of report.json (common/report/tables.h: RunReport),
// whose race_tracks this stage's collect read from race*/report.json (seen map first).
//
// The paper's Table 2 (Zheng et al. 2024): the GT ego's win-rate gain over the non-GT ego, seen
// and unseen map, per opponent kind.
nlohmann::json PaperTable2();
// {"table2": ...} of one or more runs: per opponent kind and map, GT and non-GT win rates as mean
// ± SD over ego variants, Δμ with its 95 % CI, the paired t-test over variants, how often θ and the
// outcome differ, and the paper's Δ beside; with several runs, each run's Δ (p), whether the sign
// holds across them, and the test over all their variants pooled (each run's variants are an
// independent draw of egos: n = variants x runs). `decisions`: which cut of the races (0: the
// race's own).
nlohmann::json Table2Summary(const std::vector<nlohmann::json>& runs, int decisions = 0);
// The same as Markdown.
std::string Table2Markdown(const std::vector<nlohmann::json>& runs, int decisions = 0);
// One line per run (runs of different configs): its settings (units, F⁻¹ set, features, start,
// segment length), the mean Δμ over its Table 2 rows, how many are positive and p < 0.05, how
// often the outcome differs, and the regret model's held-out agreement against its baselines.
std::string CompareMarkdown(const std::vector<nlohmann::json>& runs, int decisions = 0);
// How often the GT ego took each action, per opponent kind and map ("" without race reports).
std::string DecisionsMarkdown(const nlohmann::json& run);

}  // namespace gtos::stages
