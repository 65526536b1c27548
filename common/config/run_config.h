// A run's configuration (DESIGN §7, STYLE §6): a typed struct with one section per stage,
// shared by every role (the coordinator plans with it, workers rebuild a stage's constant model
// from it, the trainer reads its train: section), loaded from strict YAML (an unknown section or key, a wrong type or an out-of-range value
// is a one-line gtos::Error naming the file and the key), and written back into the run directory
// in canonical form (every key, defaults included) with its SHA-256.
//
//   run:        { seed, track }
//   synthesize: { generations, population, scenarios, segment_s, ... }   (issue 5)
//   enumerate:  { segments, step, horizon_s, ... }                         (issue 6)
//   train:      { epochs, hidden, lr, ... }                               (train_config.h)
//   race:       { lines, sides, opponents, ... }
// This file owns the list of sections: a new stage adds its section here. Missing keys keep
// their defaults (the paper's values); the canonical file records what was used.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "common/config/train_config.h"

namespace gtos::config {

struct RunSection {
  std::uint64_t seed = 1;
  // A track folder: a path (absolute, or relative to the working directory), or the name of a
  // shipped track under deploy/tracks/.
  std::string track = "Spielberg";
  bool operator==(const RunSection&) const = default;
};

// The Objective Space's units and F⁻¹ (DESIGN §1, common/objective/space.h).
struct ObjectiveSection {
  // normalized: V = (f_agg, f_res) / a per-axis scale fixed once per run (the standard deviation
  // of generation 0's genome V), in which d_near, the DPP kernel, F⁻¹, the opponent's location,
  // the action step, the exploration bonus and the features are measured; raw: metres and
  // seconds as measured (the behaviour before the normalized space, kept for comparison).
  std::string units = "normalized";
  std::string inverse_over = "p_no";  // p_no (the paper's) | p_all: the set F⁻¹ searches
  bool operator==(const ObjectiveSection&) const = default;
};

// Population synthesis (DESIGN §1): MO-CMA-ES over θ against a fixed scenario set.
struct SynthesizeSection {
  int generations = 50;    // optimizer generations, generation 0 = the initial population
  int population = 100;    // genomes per generation (MO-CMA-ES μ)
  int scenarios = 120;     // fixed (opponent θ, track section) scenarios per genome
  double segment_s = 8.0;  // s, one rollout
  // Scenario starts: the ego at a uniform random arc length of the planner line, the opponent
  // on the line ahead (probability 1/2) or behind, at a uniform gap in [gap_min_m, gap_max_m];
  // both start on the line at min(start_speed_mps, line speed there).
  double gap_min_m = 3.0;
  double gap_max_m = 8.0;
  double start_speed_mps = 3.0;
  double tau_max_s = 10.0;  // cap of one LiDAR step's time to collision in f_res
  // Exploration bonus (DESIGN §1): per rollout, an overtake by the ego adds overtake_agg_bonus ·
  // |f_agg|; a car–car collision of the ego adds crash_agg_bonus · |f_agg| and crash_res_bonus
  // units of restraint (in the objective section's units: one scale of f_res when normalized,
  // one second when raw).
  double overtake_agg_bonus = 0.1;
  double crash_agg_bonus = 0.1;
  double crash_res_bonus = 1.0;
  double sigma0 = 0.2;  // initial MO-CMA-ES step size, in box widths
  // Hypervolume reference in raw V = (f_agg m, f_res s): the worst values counted. The optimizer
  // minimizes (−f_agg, −f_res) in the objective section's units against (−ref_agg_m, −ref_res_s)
  // in the same units.
  double ref_agg_m = -20.0;
  double ref_res_s = 0.0;
  // Sets (DESIGN §1): P_no radius (in the objective section's units), two disjoint k-DPP subsets
  // of dpp_size each for the game trees (P_DPP1, P_DPP2), then two more of eval_dpp_size for the
  // head-to-head experiment (P_DPP3 egos, P_DPP4 non-GT opponents: agents the training trees did
  // not use); eval_dpp_size 0: none (the race stage then takes P_DPP1 and P_DPP2).
  double d_near = 0.3;
  int dpp_size = 20;
  int eval_dpp_size = 20;
  bool operator==(const SynthesizeSection&) const = default;
};

// Game-tree enumeration (DESIGN §1, issue 6): every pair of P_DPP1 x P_DPP2 plays every joint
// action sequence of an m-segment game; CFR on each tree; the regret dataset.
struct EnumerateSection {
  int segments = 4;           // m (m - 1 simultaneous decisions)
  double step = 1.0;          // epsilon: an action moves V by +-step on one axis (raw V units)
  double horizon_s = 32.0;    // T: seconds per game (T/m per segment)
  double lidar_hz = 40.0;     // f_res LiDAR rate inside the segments
  double gap_m = 4.0;         // start: the second car this far ahead on the planner line
  double start_speed_mps = 3.0;
  // Where the trees start on the planner line: "random" (a uniform arc length per pair) or
  // "fixed" (every pair at start_s_m, the race start); which car leads is drawn per pair.
  std::string start = "random";
  double start_s_m = 0.0;
  int cfr_plus = 1;           // 1: CFR+, 0: vanilla CFR
  int max_iterations = 10000; // CFR iterations per tree at most
  double target_nash_conv = 1e-3;  // m: stop CFR at this NashConv of the average policy
  int max_pairs = 0;          // 0: all |P_DPP1| x |P_DPP2| pairs; else the first max_pairs
  // The regret model's input (common/game/features.h): paper (V histories of both players with
  // masks, the candidate action and the opponent's previous action one-hot: 40 at m = 4, k = 2)
  // or race_gap (the opponent's previous action replaced by the gap after each played segment).
  std::string features = "paper";
  bool operator==(const EnumerateSection&) const = default;
};

// Head-to-head races of the online agents (DESIGN §2, Table 2): for every pairing of an ego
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

// Table 1 (the single-agent comparison, issue 15; `--stages single`): every agent drives `laps`
// laps alone from `trials` slightly different starts on every track of race.tracks. The agents:
// the lattice planner at each ego of the fresh subset (P_DPP3, else P_DPP1; the first `egos`,
// 0: all) without CFR, PPO in each mode of ppo_modes trained on run.track for ppo_steps steps
// (the paper: 1 M), and the Frenet-frame planner (the unseen opponent's) for reference.
struct SingleSection {
  int trials = 20;
  int laps = 2;
  int egos = 0;
  int ppo_steps = 1000000;
  std::string ppo_modes = "discrete,continuous";
  bool operator==(const SingleSection&) const = default;
};

struct RunConfig {
  RunSection run;
  ObjectiveSection objective;
  SynthesizeSection synthesize;
  EnumerateSection enumerate;
  RaceSection race;
  SingleSection single;
  // The train stage: the `train:` section (train_config.h), written back in its canonical form.
  TrainConfig train;

  // Throws gtos::Error ("<where>: <section>.<key> ...") when a value is out of range.
  void Validate(const std::string& where = "config") const;
  bool operator==(const RunConfig&) const = default;
};

// Estimated peak memory of each stage (bytes), from the config's sizes alone (issue 18: a config
// whose values are each in range can multiply to tens of GB). Every config is checked against
// MemoryBudgetBytes() (train_config.h) when it is parsed or validated, and refused with the keys
// to change. Upper estimates, deliberately generous (the quick preset needs ~0.1 GiB by them, the
// paper preset ~1 GiB):
//   synthesize  population x scenarios x 256 B (the tasks, results and payloads of a generation)
//               + generations x population x 2 KiB (P_all and its state.json)
//               + 16 B x (generations x population)^2 (the DPP kernel over P_no <= P_all)
//   enumerate   trees x 16^(m-1) x 64 B (every game of every tree, held until merged)
//               + the dataset: trees x 8 (16^(m-1) - 1) / 15 rows x 300 B;
//               trees = dpp_size^2 (or max_pairs), m = enumerate.segments
//   train       the dataset x 3 + EstimateModelBytes(train, 9m + 4)
//   race        starts x 4 KiB; starts = eval_dpp_size^2 (dpp_size^2 when 0) x kinds (or max_pairings)
//               x sides x lines x maps
struct MemoryEstimate {
  double synthesize = 0, enumerate = 0, train = 0, race = 0;
};
MemoryEstimate EstimateMemory(const RunConfig& config);

// The opponent kinds of race.opponents in order; throws gtos::Error for an unknown or repeated one.
std::vector<std::string> RaceOpponentKinds(const RaceSection& race);
// The tracks of race.tracks in order (run.track when empty); throws for a repeated one.
std::vector<std::string> RaceTracks(const RunConfig& config);
// The PPO modes of single.ppo_modes in order ("discrete", "continuous"); throws for another.
std::vector<std::string> SinglePpoModes(const SingleSection& single);
// Decisions per race (race.decisions, or enumerate.segments when 0).
int RaceDecisions(const RunConfig& config);

// Strict load; errors name the file and the key.
RunConfig LoadConfig(const std::filesystem::path& path);
RunConfig ParseConfig(const std::string& yaml_text, const std::string& where);

// The train: section of a run config file (the other sections are checked too; a file with only
// a train: section is a run config with every other section at its defaults).
TrainConfig LoadTrainConfig(const std::filesystem::path& path);

// Canonical YAML: every section and key in a fixed order, doubles with 17 significant digits,
// so ParseConfig(ToYaml(c)) == c and equal configs hash equally.
std::string ToYaml(const RunConfig& config);
std::string ConfigHash(const RunConfig& config);  // SHA-256 hex of ToYaml

// The run's default id on the bus (its DDS partition "gtos.run.<id>"): from the config hash and
// the run directory's absolute path, so a restarted coordinator finds its own run, and `gtos run`
// gives its private workers the same id as its coordinator.
std::string DefaultRunId(const RunConfig& config, const std::filesystem::path& run_dir);

// Resolves run.track to a folder (see RunSection::track), spelled without a trailing '/' (so its
// filename() is the track's name). Throws gtos::Error when none exists.
std::filesystem::path ResolveTrack(const std::string& track, const std::filesystem::path& deploy_dir);
// The name of a track folder however it is spelled ("tracks/Monza", "tracks/Monza/", "Monza/.",
// "."): its last real component (race_<name>/, figures/race_<name>_*.png).
std::string TrackFolderName(const std::string& track);

}  // namespace gtos::config
