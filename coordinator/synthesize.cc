#include "coordinator/synthesize.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <sstream>

#include <nlohmann/json.hpp>

#include "common/core/error.h"
#include "common/core/file.h"
#include "common/core/random.h"
#include "common/io/atomic_file.h"
#include "common/io/hash_manifest.h"
#include "common/io/json_file.h"
#include "common/io/sha256.h"
#include "common/opt/archive.h"
#include "common/opt/bounds.h"
#include "common/opt/exact_json.h"
#include "common/opt/mo_cmaes.h"
#include "common/opt/pareto.h"
#include "common/config/seeds.h"
#include "common/jobs/job.h"
#include "common/jobs/runtime.h"
#include "common/objective/population_file.h"
#include "common/objective/space.h"
#include "common/tasks/synthesize_task.h"
#include "common/viz/plot.h"

namespace gtos::coord {
namespace fs = std::filesystem;
namespace ej = opt::exact_json;
using nlohmann::json;
using config::RunConfig;
using stages::SynthesizeSection;

namespace {

// Version 2: the state carries the SHA-256 of its own content ("sha256", over the JSON without
// that field), checked before a resume uses it.
constexpr int kStateVersion = 2;

std::string ReadText(const fs::path& p) { return ReadRegularFile(p, "synthesis state", kMaxInputFileBytes); }

opt::MoCmaesOptions OptimizerOptions(const RunConfig& c) {
  const SynthesizeSection& s = c.Get<stages::SynthesizeSection>();
  opt::MoCmaesOptions o;
  for (int i = 0; i < AgentParams::kDim; ++i) {
    o.lower.push_back(AgentParams::Lower(i));
    o.upper.push_back(AgentParams::Upper(i));
  }
  o.mu = s.population;
  o.sigma0 = s.sigma0;
  o.seed = DeriveSeed(config::StageSeed(c.run.seed, stages::kSynthesizeSeedStream), 0x0C3A5ULL);
  o.reference_point = {-s.ref_agg_m, -s.ref_res_s};
  return o;
}

// --- state.json: optimizer + archive, exact ---------------------------------------------------

json ArchiveToJson(const opt::Archive& a) {
  json recs = json::array();
  for (const opt::GenomeRecord& r : a.records()) {
    recs.push_back({{"generation", r.generation},
                    {"index", r.index},
                    {"theta", ej::Doubles(r.theta)},
                    {"v", ej::Doubles({r.v[0], r.v[1]})},
                    {"crash_rate", ej::Double(r.crash_rate)},
                    {"overtake_rate", ej::Double(r.overtake_rate)}});
  }
  return recs;
}

opt::Archive ArchiveFromJson(const json& recs, const std::string& where) {
  opt::Archive a;
  if (!recs.is_array()) throw Error(where + ": 'archive' must be an array");
  for (const json& j : recs) {
    if (!j.is_object()) throw Error(where + ": archive record " + std::to_string(a.size()) + " must be an object");
    opt::GenomeRecord r;
    r.generation = static_cast<int>(ej::ReadInt(ej::Field(j, "generation", where), "generation"));
    r.index = static_cast<int>(ej::ReadInt(ej::Field(j, "index", where), "index"));
    r.theta = ej::ReadDoubles(ej::Field(j, "theta", where), "theta");
    // A short θ row would be written into population.csv under a header of 8 θ columns.
    if (r.theta.size() != static_cast<std::size_t>(AgentParams::kDim)) {
      throw Error(where + ": archive record " + std::to_string(a.size()) + " has " + std::to_string(r.theta.size()) +
                  " theta values, expected " + std::to_string(AgentParams::kDim));
    }
    for (int k = 0; k < AgentParams::kDim; ++k) {
      const double x = r.theta[static_cast<std::size_t>(k)];
      if (!(x >= AgentParams::Lower(k) && x <= AgentParams::Upper(k))) {
        throw Error(where + ": archive record " + std::to_string(a.size()) + ": theta[" + std::to_string(k) +
                    "] is outside the planner's box");
      }
    }
    const std::vector<double> v = ej::ReadDoubles(ej::Field(j, "v", where), "v");
    if (v.size() != 2) throw Error(where + ": archive record 'v' must have 2 entries");
    r.v = {v[0], v[1]};
    r.crash_rate = ej::ReadDouble(ej::Field(j, "crash_rate", where), "crash_rate");
    r.overtake_rate = ej::ReadDouble(ej::Field(j, "overtake_rate", where), "overtake_rate");
    a.Add(std::move(r));
  }
  return a;
}

// The Objective Space's scale once generation 0 fixed it (common/objective/space.h).
struct ScaleState {
  bool known = false;
  objective::ObjectiveScale scale;
};

void SaveState(const fs::path& path, const std::string& config_hash, const opt::MoCmaes& optimizer,
               const opt::Archive& archive, const ScaleState& scale) {
  json j = {{"version", kStateVersion},
            {"config_sha256", config_hash},
            {"optimizer", json::parse(optimizer.SaveState())},
            {"archive", ArchiveToJson(archive)}};
  if (scale.known) j["objective_scale"] = {{"f_agg_m", ej::Double(scale.scale.agg)}, {"f_res_s", ej::Double(scale.scale.res)}};
  j["sha256"] = io::Sha256Hex(j.dump());  // of the state without this field (RestoreChecked)
  io::WriteFileAtomic(path, j.dump() + "\n");
}

// The saved state of `config`, checked before it is used: its own SHA-256, the version, the
// config hash, every field's type (a wrong one is a one-line error naming the file), the
// optimizer's settings against the config, the archive's shape (population x generations
// records of 8 θ values in generation order).
void RestoreChecked(const fs::path& state_path, const RunConfig& config, const std::string& hash,
                    objective::Units units, opt::MoCmaes* optimizer, opt::Archive* archive, ScaleState* scale) {
  const std::string where = state_path.string();
  const std::string fix = "; delete it to restart the stage, or use a new --run-dir";
  json j = io::ParseJsonStrict(ReadText(state_path), where);
  const io::JsonView v(j, where);
  if (!j.is_object()) throw Error(where + ": not a synthesis state (a JSON object)" + fix);
  const std::int64_t version = v.Int("version", 0, 1000);
  if (version != kStateVersion) {
    throw Error(where + ": state version " + std::to_string(version) + ", this gtos writes " +
                std::to_string(kStateVersion) + fix);
  }
  const std::string recorded = v.String("sha256");
  j.erase("sha256");
  if (io::Sha256Hex(j.dump()) != recorded) {
    throw Error(where + ": content does not match the SHA-256 the run recorded in it (the file was changed)" + fix);
  }
  if (v.String("config_sha256") != hash) throw Error(where + ": state of another config; use a new --run-dir");
  try {
    *optimizer = opt::MoCmaes::RestoreState(ej::Field(j, "optimizer", where).dump());
    *archive = ArchiveFromJson(ej::Field(j, "archive", where), where);
  } catch (const Error& e) {
    const std::string what = e.what();
    throw Error(what.rfind(where, 0) == 0 ? what + fix : where + ": " + what + fix);
  } catch (const std::exception& e) {  // nlohmann type errors, a broken invariant of the saved optimizer
    throw Error(where + ": damaged synthesis state (" + OneLine(e.what()) + ")" + fix);
  }
  if (j.contains("objective_scale")) {
    const json& o = ej::Field(j, "objective_scale", where);
    scale->known = true;
    scale->scale.agg = ej::ReadDouble(ej::Field(o, "f_agg_m", where), where + ": objective_scale.f_agg_m");
    scale->scale.res = ej::ReadDouble(ej::Field(o, "f_res_s", where), where + ": objective_scale.f_res_s");
    if (!(scale->scale.agg > 0.0) || !(scale->scale.res > 0.0) || !std::isfinite(scale->scale.agg) ||
        !std::isfinite(scale->scale.res)) {
      throw Error(where + ": objective_scale: both scales must be positive" + fix);
    }
  } else if (optimizer->generation() > 0 && units == objective::Units::kNormalized) {
    throw Error(where + ": a state of generation " + std::to_string(optimizer->generation()) +
                " without its objective scale (written by another version)" + fix);
  }
  opt::MoCmaesOptions want = OptimizerOptions(config);
  const opt::MoCmaesOptions got = optimizer->options();
  if (units == objective::Units::kNormalized && optimizer->generation() > 0) {  // set after generation 0
    want.reference_point = {want.reference_point[0] / scale->scale.agg, want.reference_point[1] / scale->scale.res};
  }
  if (got.mu != want.mu || got.lower != want.lower || got.upper != want.upper || got.sigma0 != want.sigma0 ||
      got.seed != want.seed || got.reference_point != want.reference_point) {
    throw Error(where + ": the optimizer's settings (population, box, sigma0, seed, reference point) are not this "
                "config's" + fix);
  }
  const int pop = config.Get<stages::SynthesizeSection>().population;
  if (optimizer->generation() < 0 || optimizer->generation() > config.Get<stages::SynthesizeSection>().generations ||
      archive->size() != optimizer->generation() * pop) {
    throw Error(where + ": the archive holds " + std::to_string(archive->size()) + " records, expected " +
                std::to_string(pop) + " per finished generation (" + std::to_string(optimizer->generation()) + ")" + fix);
  }
  for (int r = 0; r < archive->size(); ++r) {
    if ((*archive)[r].generation != r / pop || (*archive)[r].index != r % pop) {
      throw Error(where + ": archive record " + std::to_string(r) + " is (generation " +
                  std::to_string((*archive)[r].generation) + ", index " + std::to_string((*archive)[r].index) +
                  "), expected (" + std::to_string(r / pop) + ", " + std::to_string(r % pop) + ")" + fix);
    }
  }
}

// --- synthesize/inputs.json: what the state was computed from (issue 25) --------------------
// The state holds every finished generation's results; they are a function of the config (its
// hash is in the state), the track's files and the build's results semantics. Those two are
// recorded beside it when the stage starts afresh; a resume with another track or semantics is
// refused (never a population mixing two tracks).

json InputsRecord(const jobs::JobSpec& job) {
  return {{"results_semantics", jobs::kResultsSemanticsVersion}, {"assets", jobs::AssetListText(job)}};
}

void CheckInputs(const fs::path& inputs_path, const fs::path& state_path, const json& now) {
  const std::string fix = "; delete " + state_path.string() + " to restart the stage, or use a new --run-dir";
  std::error_code ec;
  if (!fs::exists(fs::symlink_status(inputs_path, ec))) {
    throw Error(state_path.string() + ": no " + inputs_path.filename().string() +
                " beside it records which track and build it was computed with (written by an older gtos?)" + fix);
  }
  const json was = io::ReadJsonFile(inputs_path, "synthesis inputs", 1 << 20);
  const io::JsonView v(was, inputs_path.string());
  const std::int64_t semantics = v.Int("results_semantics", 0, 1000000);
  if (semantics != jobs::kResultsSemanticsVersion) {
    throw Error(state_path.string() + ": computed by a build of results-semantics version " + std::to_string(semantics) +
                ", this one is " + std::to_string(jobs::kResultsSemanticsVersion) + fix);
  }
  const std::string changes = jobs::AssetChanges(v.String("assets"), now["assets"].get<std::string>());
  if (!changes.empty()) throw Error(state_path.string() + ": computed with other inputs than now (" + changes + ")" + fix);
}

// --- progress ------------------------------------------------------------------------------

std::string Clock(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "--:--";
  const long s = std::lround(seconds);
  char buf[32];
  if (s >= 3600) {
    std::snprintf(buf, sizeof(buf), "%ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
  } else {
    std::snprintf(buf, sizeof(buf), "%02ld:%02ld", s / 60, s % 60);
  }
  return buf;
}

class ProgressBar {
 public:
  ProgressBar(bool enabled, int generation, int generations)
      : enabled_(enabled), tty_(enabled && isatty(STDERR_FILENO)), gen_(generation), gens_(generations),
        t0_(std::chrono::steady_clock::now()) {}

  void Update(int done, int total) {
    if (!enabled_) return;
    const double el = Elapsed();
    if (!tty_) {
      // A log, not a terminal: one line per tenth of the generation.
      const int decile = total > 0 ? done * 10 / total : 10;
      if (decile <= last_decile_ || done >= total) return;
      last_decile_ = decile;
      const double r = el > 0 ? done / el : 0.0;
      std::fprintf(stderr, "synthesize gen %d/%d: %d/%d genomes  %.2f genomes/s  ETA %s\n", gen_ + 1, gens_, done,
                   total, r, Clock(r > 0 ? (total - done) / r : std::numeric_limits<double>::quiet_NaN()).c_str());
      std::fflush(stderr);
      return;
    }
    const double rate = el > 0 ? done / el : 0.0;
    const double eta = rate > 0 ? (total - done) / rate : std::numeric_limits<double>::quiet_NaN();
    constexpr int kWidth = 30;
    const int filled = total > 0 ? done * kWidth / total : kWidth;
    std::string bar(static_cast<std::size_t>(filled), '#');
    bar.resize(kWidth, '.');
    std::fprintf(stderr, "\rsynthesize gen %d/%d [%s] %d/%d genomes  %.2f genomes/s  ETA %s   ", gen_ + 1, gens_,
                 bar.c_str(), done, total, rate, Clock(eta).c_str());
    std::fflush(stderr);
  }

  void Finish(int total, double archive_hv, const GenerationStats& st) {
    if (!enabled_) return;
    if (tty_) std::fputc('\n', stderr);
    const double el = Elapsed();
    std::fprintf(stderr,
                 "synthesize gen %d/%d: %d genomes in %s (%.2f genomes/s); mean V = (%.3f m, %.3f s), crash %.2f, "
                 "overtake %.2f, front hypervolume %.4g m*s\n",
                 gen_ + 1, gens_, total, Clock(el).c_str(), el > 0 ? total / el : 0.0, st.mean_f_agg, st.mean_f_res,
                 st.crash_rate, st.overtake_rate, archive_hv);
    std::fflush(stderr);
  }

 private:
  double Elapsed() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  }
  bool enabled_, tty_;
  int gen_, gens_;
  int last_decile_ = 0;
  std::chrono::steady_clock::time_point t0_;
};

// --- statistics and outputs ----------------------------------------------------------------

std::vector<GenerationStats> History(const opt::Archive& archive, const opt::MoCmaes& optimizer) {
  std::vector<GenerationStats> out;
  const auto& hist = optimizer.history();
  for (const opt::MoGenerationRecord& h : hist) {
    GenerationStats st;
    st.generation = h.generation;
    st.archive_hypervolume = h.archive_hypervolume;
    st.population_hypervolume = h.population_hypervolume;
    int n = 0;
    st.best_f_agg = st.best_f_res = -std::numeric_limits<double>::infinity();
    for (const opt::GenomeRecord& r : archive.records()) {
      if (r.generation != h.generation) continue;
      ++n;
      st.mean_f_agg += r.v[0];
      st.mean_f_res += r.v[1];
      st.best_f_agg = std::max(st.best_f_agg, r.v[0]);
      st.best_f_res = std::max(st.best_f_res, r.v[1]);
      st.crash_rate += r.crash_rate;
      st.overtake_rate += r.overtake_rate;
    }
    if (n > 0) {
      st.mean_f_agg /= n;
      st.mean_f_res /= n;
      st.crash_rate /= n;
      st.overtake_rate /= n;
    }
    out.push_back(st);
  }
  return out;
}

// The Objective Space figures are drawn in the run's units (normalized: V / scale, the scale
// given in the axis label; raw: metres and seconds); the per-generation means stay raw.
void WriteFigures(const fs::path& dir, const opt::Archive& archive, const opt::PopulationSets& sets,
                  const std::vector<GenerationStats>& hist, const objective::SpaceSpec& space) {
  fs::create_directories(dir);
  const bool raw = space.units == objective::Units::kRaw;
  char label_agg[96], label_res[96];
  std::snprintf(label_agg, sizeof label_agg, "f_agg / %.3g m (normalized)", space.scale.agg);
  std::snprintf(label_res, sizeof label_res, "f_res / %.3g s (normalized)", space.scale.res);
  std::vector<double> g, ma, ba, mr, br, cr, ov, hv;
  for (const GenerationStats& s : hist) {
    g.push_back(s.generation);
    ma.push_back(s.mean_f_agg);
    ba.push_back(s.best_f_agg);
    mr.push_back(s.mean_f_res);
    br.push_back(s.best_f_res);
    cr.push_back(s.crash_rate);
    ov.push_back(s.overtake_rate);
    hv.push_back(s.archive_hypervolume);
  }
  const Rgb blue{31, 119, 180}, orange{255, 127, 14}, green{44, 160, 44}, red{214, 39, 40}, grey{170, 170, 170},
      purple{148, 103, 189};
  std::vector<Plot> panels;
  Plot agg("Aggressiveness per generation", "generation", "f_agg (m)");
  agg.Line("mean", g, ma, blue);
  agg.Line("best", g, ba, orange);
  panels.push_back(agg);
  Plot res("Restraint per generation", "generation", "f_res (s)");
  res.Line("mean", g, mr, blue);
  res.Line("best", g, br, orange);
  panels.push_back(res);
  Plot rates("Crash and overtake rates", "generation", "rate (fraction of scenarios)");
  rates.Line("crash rate", g, cr, red);
  rates.Line("overtake rate", g, ov, green);
  rates.SetYRange(0.0, 1.0);
  panels.push_back(rates);
  Plot hvp("Hypervolume of the front of P_all", "generation", raw ? "hypervolume (m*s)" : "hypervolume (normalized V)");
  hvp.Line("front of P_all", g, hv, purple);
  panels.push_back(hvp);
  SavePlots(dir / "cmaes_progress.png", panels, 2, 760, 520);

  auto xy = [&](const std::vector<int>& ids, std::vector<double>* x, std::vector<double>* y) {
    for (int i : ids) {
      x->push_back(archive[i].v[0] / space.scale.agg);
      y->push_back(archive[i].v[1] / space.scale.res);
    }
  };
  Plot os("Objective Space: P_all, P_no, P_pf, DPP subsets", raw ? "f_agg (m)" : label_agg,
          raw ? "f_res (s)" : label_res);
  std::vector<int> all(static_cast<std::size_t>(archive.size()));
  for (int i = 0; i < archive.size(); ++i) all[static_cast<std::size_t>(i)] = i;
  std::vector<double> x, y;
  xy(all, &x, &y);
  os.Scatter("P_all (" + std::to_string(all.size()) + ")", x, y, grey, 2);
  x.clear();
  y.clear();
  xy(sets.near_optimal, &x, &y);
  os.Scatter("P_no (" + std::to_string(sets.near_optimal.size()) + ")", x, y, blue, 3);
  x.clear();
  y.clear();
  xy(sets.pareto, &x, &y);
  os.Scatter("P_pf (" + std::to_string(sets.pareto.size()) + ")", x, y, red, 4);
  const Rgb dpp_colors[4] = {green, orange, purple, Rgb{140, 86, 75}};
  for (std::size_t s = 0; s < sets.dpp.size() && s < 4; ++s) {
    x.clear();
    y.clear();
    xy(sets.dpp[s], &x, &y);
    os.Scatter("P_DPP" + std::to_string(s + 1) + " (" + std::to_string(sets.dpp[s].size()) + ")", x, y,
               dpp_colors[s], 7, /*hollow=*/true);
  }
  SavePlots(dir / "objective_space.png", {os}, 1, 1000, 760);
}

void WriteSummary(const fs::path& path, const std::vector<GenerationStats>& hist, const opt::Archive& archive,
                  const opt::PopulationSets& sets, const std::string& sets_error) {
  json gens = json::array();
  for (const GenerationStats& s : hist) {
    gens.push_back({{"generation", s.generation},
                    {"mean_f_agg_m", s.mean_f_agg},
                    {"mean_f_res_s", s.mean_f_res},
                    {"best_f_agg_m", s.best_f_agg},
                    {"best_f_res_s", s.best_f_res},
                    {"crash_rate", s.crash_rate},
                    {"overtake_rate", s.overtake_rate},
                    {"archive_hypervolume", s.archive_hypervolume},
                    {"population_hypervolume", s.population_hypervolume}});
  }
  json dpp = json::array();
  for (const auto& d : sets.dpp) dpp.push_back(d.size());
  json j = {{"generations", gens},
            {"p_all", archive.size()},
            {"p_pf", sets.pareto.size()},
            {"p_no", sets.near_optimal.size()},
            {"p_dpp", dpp}};
  if (!sets_error.empty()) j["sets_error"] = sets_error;
  io::WriteJsonAtomic(path, j);
}

}  // namespace

SynthesisSummary RunSynthesis(const StageContext& options, int max_generations) {
  const RunConfig& config = *options.config;
  config.Validate();
  const SynthesizeSection& sc = config.Get<stages::SynthesizeSection>();
  const std::string hash = ConfigHash(config);
  const fs::path stage_dir = options.run_dir / "synthesize";
  fs::create_directories(stage_dir);
  const fs::path state_path = stage_dir / "state.json";

  const fs::path track_dir = config::ResolveTrack(config.run.track, options.deploy_dir);
  const objective::Units units = objective::ParseUnits(config.objective.units, "objective.units");

  // Fresh start or resume.
  opt::MoCmaes optimizer(OptimizerOptions(config));
  opt::Archive archive;
  ScaleState scale;
  if (units == objective::Units::kRaw) scale.known = true;  // (1, 1)
  std::error_code exists_ec;
  const fs::path inputs_path = stage_dir / "inputs.json";
  const json inputs = InputsRecord(tasks::SynthesizeJob(config, options.run_id, track_dir, 0));
  if (fs::exists(fs::symlink_status(state_path, exists_ec))) {
    CheckInputs(inputs_path, state_path, inputs);
    RestoreChecked(state_path, config, hash, units, &optimizer, &archive, &scale);
  } else {
    io::WriteJsonAtomic(inputs_path, inputs);
  }

  SynthesisSummary summary;
  // One local executor for every generation: it keeps the job's constant model (track, line,
  // scenario set) from one generation to the next, as a worker does.
  jobs::LocalJobExecutor local(options.workers, jobs::JobEnvironment{options.lut_path});
  jobs::JobExecutor* executor = options.jobs != nullptr ? options.jobs : &local;
  std::vector<int> all_scenarios(static_cast<std::size_t>(sc.scenarios));
  for (int j = 0; j < sc.scenarios; ++j) all_scenarios[static_cast<std::size_t>(j)] = j;
  std::vector<objective::EvalTask> tasks(static_cast<std::size_t>(sc.population));
  while (optimizer.generation() < sc.generations &&
         (max_generations < 0 || summary.generations_run < max_generations)) {
    const int g = optimizer.generation();
    for (int i = 0; i < sc.population; ++i) {
      objective::EvalTask& t = tasks[static_cast<std::size_t>(i)];
      t.run_seed = config.run.seed;
      t.generation = g;
      t.genome = i;
      const Eigen::VectorXd x = optimizer.Candidate(i);
      for (int k = 0; k < AgentParams::kDim; ++k) {
        t.theta.theta[k] = std::clamp(x[k], AgentParams::Lower(k), AgentParams::Upper(k));
      }
      t.scenarios = all_scenarios;
    }
    if (options.jobs != nullptr) {
      json m = {{"generation", g}, {"generations", sc.generations}, {"archive", archive.size()}};
      if (g > 0) {
        const std::vector<GenerationStats> h = History(archive, optimizer);
        m["front_hypervolume"] = h.back().archive_hypervolume;
        m["crash_rate"] = h.back().crash_rate;
        m["overtake_rate"] = h.back().overtake_rate;
      }
      options.jobs->SetStageMetrics(m.dump());
    }
    ProgressBar bar(options.progress, g, sc.generations);
    std::vector<std::string> payloads;
    payloads.reserve(tasks.size());
    for (const objective::EvalTask& t : tasks) payloads.push_back(tasks::EncodeEvalTask(t));
    const std::vector<std::string> raw = executor->Run(tasks::SynthesizeJob(config, options.run_id, track_dir, g), payloads,
                                                       [&](int done, int total) { bar.Update(done, total); });
    std::vector<objective::EvalResult> results;
    for (int i = 0; i < sc.population; ++i) {
      results.push_back(tasks::DecodeEvalResult(raw.at(static_cast<std::size_t>(i))));
      const objective::EvalResult& r = results.back();
      if (r.generation != g || r.genome != i || r.outcomes.size() != all_scenarios.size()) {
        throw Error("synthesize: executor returned a result for (generation " + std::to_string(r.generation) +
                    ", genome " + std::to_string(r.genome) + ") in place of (" + std::to_string(g) + ", " +
                    std::to_string(i) + ")");
      }
    }
    if (!scale.known) {
      // Generation 0 fixes the units: the spread of its genomes' raw V (before the bonus).
      std::vector<opt::Point2> raw_v;
      for (const objective::EvalResult& r : results) {
        const objective::GenomeScore s = objective::Score(r, objective::BonusWeights{0.0, 0.0, 0.0});
        raw_v.push_back({s.v[0], s.v[1]});
      }
      scale.scale = objective::SpreadScale(raw_v);
      scale.known = true;
      optimizer.SetReferencePoint({-sc.ref_agg_m / scale.scale.agg, -sc.ref_res_s / scale.scale.res});
    }
    // The bonus in the space's units: "+1 restraint" is one scale of f_res (one second when raw).
    const objective::BonusWeights bonus{sc.overtake_agg_bonus, sc.crash_agg_bonus, sc.crash_res_bonus * scale.scale.res};
    for (int i = 0; i < sc.population; ++i) {
      const objective::EvalResult& r = results[static_cast<std::size_t>(i)];
      const objective::GenomeScore s = objective::Score(r, bonus);
      opt::GenomeRecord rec;
      rec.generation = g;
      rec.index = i;
      rec.theta.assign(tasks[static_cast<std::size_t>(i)].theta.theta.begin(),
                       tasks[static_cast<std::size_t>(i)].theta.theta.end());
      rec.v = {s.v[0], s.v[1]};
      rec.crash_rate = s.crash_rate;
      rec.overtake_rate = s.overtake_rate;
      archive.Add(std::move(rec));
      optimizer.Tell(g, i, {-s.v[0] / scale.scale.agg, -s.v[1] / scale.scale.res});
    }
    SaveState(state_path, hash, optimizer, archive, scale);
    ++summary.generations_run;
    const std::vector<GenerationStats> hist = History(archive, optimizer);
    bar.Finish(sc.population, hist.back().archive_hypervolume, hist.back());
  }
  summary.generations_done = optimizer.generation();
  summary.history = History(archive, optimizer);
  if (optimizer.generation() < sc.generations) return summary;

  // Sets and outputs, in the space's units.
  objective::SpaceSpec space;
  space.units = units;
  space.inverse_over = objective::ParseInverseOver(config.objective.inverse_over, "objective.inverse_over");
  space.scale = scale.scale;
  opt::SetsOptions so;
  so.d_near = sc.d_near;
  so.scaling = opt::VScaling::kGiven;
  so.scale = {space.scale.agg, space.scale.res};
  so.dpp.k = sc.dpp_size;
  so.dpp.count = 2;
  if (sc.eval_dpp_size > 0) so.dpp.extra_sizes = {sc.eval_dpp_size, sc.eval_dpp_size};
  so.seed = DeriveSeed(config::StageSeed(config.run.seed, stages::kSynthesizeSeedStream), 0xD99ULL);
  opt::PopulationSets sets;
  std::string sets_error;
  try {
    sets = opt::ComputeSets(archive, so);
  } catch (const Error& e) {
    sets_error = e.what();
    const Eigen::MatrixXd v = opt::ScaledObjectiveSpace(archive, so.scaling, so.scale);
    sets.pareto = opt::ParetoFront(-v);
    sets.near_optimal = opt::NearOptimal(v, sets.pareto, sc.d_near);
    sets.dpp.clear();
  }
  objective::WriteSpaceSpec(options.run_dir / "objective_space.json", space);
  objective::WritePopulationCsv(options.run_dir / "population.csv", archive, sets);
  io::RecordFileHash(options.run_dir, "population.csv");  // checked before the later stages read it
  io::RecordFileHash(options.run_dir, "objective_space.json");
  WriteFigures(options.run_dir / "figures", archive, sets, summary.history, space);
  WriteSummary(stage_dir / "summary.json", summary.history, archive, sets, sets_error);
  summary.p_all = archive.size();
  summary.p_pf = static_cast<int>(sets.pareto.size());
  summary.p_no = static_cast<int>(sets.near_optimal.size());
  for (const auto& d : sets.dpp) summary.dpp_sizes.push_back(static_cast<int>(d.size()));
  if (!sets_error.empty()) {
    throw Error("synthesize: no DPP subsets (P_no has " + std::to_string(sets.near_optimal.size()) + " points, 2 x " +
                "synthesize.dpp_size + 2 x synthesize.eval_dpp_size = " +
                std::to_string(2 * sc.dpp_size + 2 * sc.eval_dpp_size) + " needed; raise synthesize.d_near or " +
                "synthesize.generations, or lower synthesize.dpp_size / eval_dpp_size); population.csv and figures " +
                "written without them [" + sets_error + "]");
  }
  summary.finished = true;
  return summary;
}

void PrintSynthesisSummary(const SynthesisSummary& s, const StageContext& c, double wall_s) {
  std::string dpp;
  for (int d : s.dpp_sizes) dpp += (dpp.empty() ? "" : ", ") + std::to_string(d);
  std::fprintf(stderr,
               "synthesize: %d generations (%d in this call) in %.1f s on %d workers; P_all %d, P_pf %d, "
               "P_no %d, DPP [%s]; outputs in %s\n",
               s.generations_done, s.generations_run, wall_s, c.workers, s.p_all, s.p_pf, s.p_no, dpp.c_str(),
               c.run_dir.c_str());
}

void VerifyPopulation(const StageContext& c) {
  io::VerifyFileHash(c.run_dir, "population.csv",
                     "rerun --stages synthesize (it rewrites the file from synthesize/state.json)");
}

GTOS_STAGE_RUN(synthesize) {
  return StageRunOf<SynthesisSummary>([](const StageContext& c) { return RunSynthesis(c); }, PrintSynthesisSummary);
}

}  // namespace gtos::coord
