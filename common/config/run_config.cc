#include "common/config/run_config.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <vector>

#include "common/core/error.h"
#include "common/core/file.h"
#include "common/core/strict_yaml.h"
#include "common/io/sha256.h"

namespace gtos::config {
namespace {

// Each section is described once, by a function that visits its fields with a visitor: the
// reader (YAML → struct, strict), the range checker (struct → errors) and the writer
// (struct → canonical YAML) all walk the same list.
template <class V>
void VisitRun(RunSection& s, V& v) {
  v.U64("seed", &s.seed);
  v.String("track", &s.track);
}

template <class V>
void VisitObjective(ObjectiveSection& s, V& v) {
  v.String("units", &s.units);
  v.String("inverse_over", &s.inverse_over);
}

template <class V>
void VisitSynthesize(SynthesizeSection& s, V& v) {
  v.Int("generations", &s.generations, 1, 100000);
  v.Int("population", &s.population, 2, 100000);
  v.Int("scenarios", &s.scenarios, 1, 100000);
  v.Double("segment_s", &s.segment_s, 0.1, 600.0);
  v.Double("gap_min_m", &s.gap_min_m, 1.0, 50.0);
  v.Double("gap_max_m", &s.gap_max_m, 1.0, 50.0);
  v.Double("start_speed_mps", &s.start_speed_mps, 0.0, 20.0);
  v.Double("tau_max_s", &s.tau_max_s, 0.1, 100.0);
  v.Double("overtake_agg_bonus", &s.overtake_agg_bonus, 0.0, 10.0);
  v.Double("crash_agg_bonus", &s.crash_agg_bonus, 0.0, 10.0);
  v.Double("crash_res_bonus", &s.crash_res_bonus, 0.0, 100.0);
  v.Double("sigma0", &s.sigma0, 1e-6, 1.0);
  v.Double("ref_agg_m", &s.ref_agg_m, -1000.0, 1000.0);
  v.Double("ref_res_s", &s.ref_res_s, -1000.0, 1000.0);
  v.Double("d_near", &s.d_near, 0.0, 1000.0);
  v.Int("dpp_size", &s.dpp_size, 1, 10000);
  v.Int("eval_dpp_size", &s.eval_dpp_size, 0, 10000);
}

template <class V>
void VisitEnumerate(EnumerateSection& s, V& v) {
  v.Int("segments", &s.segments, 2, 6);
  v.Double("step", &s.step, 1e-6, 1000.0);
  v.Double("horizon_s", &s.horizon_s, 0.1, 3600.0);
  v.Double("lidar_hz", &s.lidar_hz, 1.0, 100.0);  // a racer bundle carries it: [1, 100] Hz there too
  v.Double("gap_m", &s.gap_m, 1.0, 50.0);
  v.Double("start_speed_mps", &s.start_speed_mps, 0.0, 20.0);
  v.String("start", &s.start);
  v.Double("start_s_m", &s.start_s_m, 0.0, 1e6);
  v.Int("cfr_plus", &s.cfr_plus, 0, 1);
  v.Int("max_iterations", &s.max_iterations, 1, 10000000);
  v.Double("target_nash_conv", &s.target_nash_conv, 0.0, 1000.0);
  v.Int("max_pairs", &s.max_pairs, 0, 1000000);
  v.String("features", &s.features);
}

template <class V>
void VisitRace(RaceSection& s, V& v) {
  v.Int("lines", &s.lines, 1, 100000);
  v.Int("sides", &s.sides, 1, 2);
  v.String("start", &s.start);
  v.Double("lateral_m", &s.lateral_m, 0.0, 5.0);
  v.Int("decisions", &s.decisions, 0, 6);
  v.String("opponents", &s.opponents);
  v.String("unseen", &s.unseen);
  v.Int("max_pairings", &s.max_pairings, 0, 1000000);
  v.Int("control_action", &s.control_action, -1, 3);
  v.OptionalString("tracks", &s.tracks);
}

template <class V>
void VisitSingle(SingleSection& s, V& v) {
  v.Int("trials", &s.trials, 1, 100000);
  v.Int("laps", &s.laps, 1, 16);
  v.Int("egos", &s.egos, 0, 10000);
  v.Int("ppo_steps", &s.ppo_steps, 7000, 100000000);
  v.OptionalString("ppo_modes", &s.ppo_modes);
}

template <class V>
void VisitSections(RunConfig& c, V& v) {
  v.Section("run", [&] { VisitRun(c.run, v); });
  v.Section("objective", [&] { VisitObjective(c.objective, v); });
  v.Section("synthesize", [&] { VisitSynthesize(c.synthesize, v); });
  v.Section("enumerate", [&] { VisitEnumerate(c.enumerate, v); });
  v.Section("race", [&] { VisitRace(c.race, v); });
  v.Section("single", [&] { VisitSingle(c.single, v); });
}

std::string Num(double x) {
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.17g", x);
  return buf;
}

std::string RangeText(double lo, double hi) { return "[" + Num(lo) + ", " + Num(hi) + "]"; }

// Checks ranges of an in-memory config.
struct Checker {
  std::string where, section;
  void Section(const char* name, const auto& body) {
    section = name;
    body();
  }
  std::string Key(const char* key) const { return where + ": " + section + "." + key; }
  void Int(const char* key, int* v, int lo, int hi) const {
    if (*v < lo || *v > hi) {
      throw Error(Key(key) + " = " + std::to_string(*v) + " is outside " + RangeText(lo, hi));
    }
  }
  void Double(const char* key, double* v, double lo, double hi) const {
    if (!std::isfinite(*v) || *v < lo || *v > hi) {
      throw Error(Key(key) + " = " + Num(*v) + " is outside " + RangeText(lo, hi));
    }
  }
  void U64(const char*, std::uint64_t*) const {}
  void String(const char* key, std::string* v) const {
    if (v->empty()) throw Error(Key(key) + " must not be empty");
  }
  void OptionalString(const char*, std::string*) const {}
};

// Strict YAML reader: sections and keys must be known, values of the right type and in range.
struct Reader {
  std::string where;
  YAML::Node root;
  const YAML::Node* node = nullptr;  // the section being read (null: absent)
  std::string section;
  std::vector<std::string> known_sections, known_keys;
  Checker checker{where, ""};

  std::string Key(const std::string& key) const { return where + ": " + section + "." + key; }

  void Section(const char* name, const auto& body) {
    known_sections.emplace_back(name);
    section = name;
    checker.section = name;
    known_keys.clear();
    // Const access: a missing section is not created (and yields an invalid node).
    const YAML::Node n = static_cast<const YAML::Node&>(root)[name];
    if (n && !n.IsNull() && !n.IsMap()) throw Error(where + ": '" + section + "' must be a mapping");
    node = (n && n.IsMap()) ? &n : nullptr;
    body();
    if (node) {
      for (const auto& kv : *node) {
        const std::string key = kv.first.as<std::string>();
        bool ok = false;
        for (const std::string& k : known_keys) ok = ok || k == key;
        if (!ok) {
          std::string list;
          for (const std::string& k : known_keys) list += (list.empty() ? "" : ", ") + k;
          throw Error(Key(yaml::Quote(key)) + ": unknown key (known: " + list + ")");
        }
      }
    }
    node = nullptr;
  }
  YAML::Node Value(const char* key) {
    known_keys.emplace_back(key);
    if (!node) return YAML::Node(YAML::NodeType::Undefined);
    const YAML::Node v = (*node)[key];
    if (v && !v.IsScalar()) throw Error(Key(key) + ": expected a scalar value");
    return v;
  }
  void Int(const char* key, int* out, int lo, int hi) {
    const YAML::Node v = Value(key);
    if (!v) return;
    try {
      *out = v.as<int>();
    } catch (const YAML::Exception&) {
      throw Error(Key(key) + ": expected an integer, got '" + yaml::Quote(v.Scalar()) + "'");
    }
    checker.Int(key, out, lo, hi);
  }
  void Double(const char* key, double* out, double lo, double hi) {
    const YAML::Node v = Value(key);
    if (!v) return;
    try {
      *out = v.as<double>();
    } catch (const YAML::Exception&) {
      throw Error(Key(key) + ": expected a number, got '" + yaml::Quote(v.Scalar()) + "'");
    }
    checker.Double(key, out, lo, hi);
  }
  void U64(const char* key, std::uint64_t* out) {
    const YAML::Node v = Value(key);
    if (!v) return;
    const std::string t = v.Scalar();
    bool ok = !t.empty() && t.size() <= 19;
    for (char ch : t) ok = ok && ch >= '0' && ch <= '9';
    if (!ok) throw Error(Key(key) + ": expected an integer in [0, 9223372036854775807], got '" + yaml::Quote(t) + "'");
    *out = std::stoull(t);
  }
  void String(const char* key, std::string* out) {
    const YAML::Node v = Value(key);
    if (!v) return;
    *out = v.Scalar();
    checker.String(key, out);
  }
  // A scalar (a comma-separated list) or a YAML sequence of scalars, kept as "a,b,c".
  void OptionalString(const char* key, std::string* out) {
    known_keys.emplace_back(key);
    if (!node) return;
    const YAML::Node v = (*node)[key];
    if (!v || v.IsNull()) return;
    if (v.IsScalar()) {
      *out = v.Scalar();
      return;
    }
    if (!v.IsSequence()) throw Error(Key(key) + ": expected a list of names");
    out->clear();
    for (const auto& item : v) {
      if (!item.IsScalar()) throw Error(Key(key) + ": expected a list of names");
      *out += (out->empty() ? "" : ",") + item.Scalar();
    }
  }
};

struct Writer {
  std::string out;
  void Section(const char* name, const auto& body) {
    out += std::string(name) + ":\n";
    body();
  }
  void Int(const char* key, int* v, int, int) { out += "  " + std::string(key) + ": " + std::to_string(*v) + "\n"; }
  void Double(const char* key, double* v, double, double) { out += "  " + std::string(key) + ": " + Num(*v) + "\n"; }
  void U64(const char* key, std::uint64_t* v) { out += "  " + std::string(key) + ": " + std::to_string(*v) + "\n"; }
  void String(const char* key, std::string* v) {
    // Double-quoted YAML scalar: quotes and backslashes escaped, control characters as \xHH.
    std::string q;
    for (char ch : *v) {
      if (ch == '"' || ch == '\\') {
        q += '\\';
        q += ch;
      } else if (static_cast<unsigned char>(ch) < 0x20 || ch == 0x7F) {
        char buf[8];  // a control character (a line break would fold): YAML's \xHH escape
        std::snprintf(buf, sizeof buf, "\\x%02X", static_cast<unsigned char>(ch));
        q += buf;
      } else {
        q += ch;
      }
    }
    out += "  " + std::string(key) + ": \"" + q + "\"\n";
  }
  void OptionalString(const char* key, std::string* v) { String(key, v); }
};

void OneOf(const std::string& where, const char* key, const std::string& v, std::initializer_list<const char*> known) {
  std::string list;
  for (const char* k : known) {
    if (v == k) return;
    list += (list.empty() ? "\"" : ", \"") + std::string(k) + "\"";
  }
  throw Error(where + ": " + key + " = \"" + v + "\": expected " + list);
}

void CrossChecks(const RunConfig& c, const std::string& where) {
  OneOf(where, "objective.units", c.objective.units, {"normalized", "raw"});
  OneOf(where, "objective.inverse_over", c.objective.inverse_over, {"p_no", "p_all"});
  OneOf(where, "enumerate.features", c.enumerate.features, {"paper", "race_gap"});
  OneOf(where, "race.start", c.race.start, {"side_by_side", "staggered"});
  OneOf(where, "race.unseen", c.race.unseen, {"frenet", "pursuit"});
  if (c.race.decisions > c.enumerate.segments) {
    throw Error(where + ": race.decisions = " + std::to_string(c.race.decisions) + " exceeds enumerate.segments = " +
                std::to_string(c.enumerate.segments) + " (the regret features hold m segments of history)");
  }
  const SynthesizeSection& s = c.synthesize;
  if (s.gap_min_m > s.gap_max_m) {
    throw Error(where + ": synthesize.gap_min_m = " + Num(s.gap_min_m) + " exceeds synthesize.gap_max_m = " +
                Num(s.gap_max_m));
  }
  const EnumerateSection& e = c.enumerate;
  if (e.start != "random" && e.start != "fixed") {
    throw Error(where + ": enumerate.start = \"" + e.start + "\": expected \"random\" or \"fixed\"");
  }
  try {
    RaceOpponentKinds(c.race);
    SinglePpoModes(c.single);
    RaceTracks(c);
  } catch (const Error& err) {
    throw Error(where + ": " + err.what());
  }
  // Sizes and their products before anything is allocated (the memory budget, run_config.h).
  const MemoryEstimate m = EstimateMemory(c);
  const double budget = MemoryBudgetBytes();
  auto refuse = [&](const char* stage, double need, const std::string& keys) {
    throw Error(where + ": the " + std::string(stage) + " stage of this config needs about " + BytesText(need) +
                ", more than the memory budget of " + BytesText(budget) +
                " ($GTOS_MEMORY_BUDGET_GIB or this host's memory); lower " + keys);
  };
  if (m.synthesize > budget) {
    refuse("synthesize", m.synthesize,
           "synthesize.population x synthesize.scenarios (now " + std::to_string(s.population) + " x " +
               std::to_string(s.scenarios) + ") or synthesize.generations x synthesize.population (now " +
               std::to_string(s.generations) + " x " + std::to_string(s.population) + ")");
  }
  if (m.enumerate > budget) {
    refuse("enumerate", m.enumerate,
           "synthesize.dpp_size (now " + std::to_string(s.dpp_size) + ", trees = its square), enumerate.max_pairs or "
           "enumerate.segments (now " + std::to_string(e.segments) + ")");
  }
  if (m.train > budget) {
    refuse("train", m.train, "the dataset (synthesize.dpp_size, enumerate.max_pairs, enumerate.segments) or train.hidden");
  }
  if (m.race > budget) {
    refuse("race", m.race,
           "race.lines x race.sides (now " + std::to_string(c.race.lines) + " x " + std::to_string(c.race.sides) +
               ") or race.max_pairings");
  }
}

}  // namespace

MemoryEstimate EstimateMemory(const RunConfig& c) {
  // Doubles: the products of in-range values would overflow 64-bit integers (1e5^4).
  const SynthesizeSection& s = c.synthesize;
  const EnumerateSection& e = c.enumerate;
  MemoryEstimate m;
  const double p_all = static_cast<double>(s.generations) * s.population;
  m.synthesize = 256.0 * s.population * s.scenarios + 2048.0 * p_all + 16.0 * p_all * p_all;
  const double pairs = static_cast<double>(s.dpp_size) * s.dpp_size;
  const double trees = e.max_pairs > 0 ? std::min<double>(e.max_pairs, pairs) : pairs;
  const double games = std::pow(16.0, e.segments - 1);
  const double rows = trees * 8.0 * (games - 1.0) / 15.0;  // 8 x sum_{d < m-1} 16^d per tree
  const double dataset = rows * 300.0;
  m.enumerate = trees * games * 64.0 + dataset;
  m.train = 3.0 * dataset + EstimateModelBytes(c.train, 9 * e.segments + 4);
  std::size_t kinds = 1;
  for (char ch : c.race.opponents) kinds += ch == ',' ? 1 : 0;
  // The races' egos x opponents: the fresh evaluation subsets when drawn, else the trees' pairs.
  const double race_pairs = s.eval_dpp_size > 0 ? static_cast<double>(s.eval_dpp_size) * s.eval_dpp_size : pairs;
  const double pairings = c.race.max_pairings > 0 ? std::min<double>(c.race.max_pairings, race_pairs * static_cast<double>(kinds))
                                                  : race_pairs * static_cast<double>(kinds);
  double maps = 1.0;
  for (char ch : c.race.tracks) maps += ch == ',' ? 1.0 : 0.0;
  m.race = 4096.0 * pairings * c.race.sides * c.race.lines * maps;
  return m;
}

std::vector<std::string> RaceOpponentKinds(const RaceSection& race) {
  std::vector<std::string> out;
  std::string item;
  for (std::size_t i = 0; i <= race.opponents.size(); ++i) {
    if (i == race.opponents.size() || race.opponents[i] == ',') {
      if (item != "non_gt" && item != "random" && item != "unseen") {
        throw Error("race.opponents = \"" + race.opponents + "\": '" + item +
                    "' is not an opponent kind (a comma-separated list of non_gt, random, unseen)");
      }
      if (std::find(out.begin(), out.end(), item) != out.end()) {
        throw Error("race.opponents = \"" + race.opponents + "\": '" + item + "' is listed twice");
      }
      out.push_back(item);
      item.clear();
    } else if (race.opponents[i] != ' ') {
      item += race.opponents[i];
    }
  }
  return out;
}

std::vector<std::string> SinglePpoModes(const SingleSection& single) {
  std::vector<std::string> out;
  std::string item;
  for (std::size_t i = 0; i <= single.ppo_modes.size(); ++i) {
    if (i == single.ppo_modes.size() || single.ppo_modes[i] == ',') {
      if (!item.empty()) {
        if (item != "discrete" && item != "continuous") {
          throw Error("single.ppo_modes = \"" + single.ppo_modes + "\": '" + item + "' (known: discrete, continuous)");
        }
        for (const std::string& m : out) {
          if (m == item) throw Error("single.ppo_modes = \"" + single.ppo_modes + "\": '" + item + "' is listed twice");
        }
        out.push_back(item);
      }
      item.clear();
    } else if (single.ppo_modes[i] != ' ') {
      item += single.ppo_modes[i];
    }
  }
  return out;
}

std::vector<std::string> RaceTracks(const RunConfig& config) {
  if (config.race.tracks.empty()) return {config.run.track};
  std::vector<std::string> out;
  std::string item;
  const std::string& list = config.race.tracks;
  for (std::size_t i = 0; i <= list.size(); ++i) {
    if (i == list.size() || list[i] == ',') {
      if (item.empty()) throw Error("race.tracks = \"" + list + "\": an empty track name");
      if (std::find(out.begin(), out.end(), item) != out.end()) {
        throw Error("race.tracks = \"" + list + "\": '" + item + "' is listed twice");
      }
      out.push_back(item);
      item.clear();
    } else if (list[i] != ' ') {
      item += list[i];
    }
  }
  return out;
}

int RaceDecisions(const RunConfig& config) {
  return config.race.decisions > 0 ? config.race.decisions : config.enumerate.segments;
}

void RunConfig::Validate(const std::string& where) const {
  RunConfig copy = *this;
  Checker checker{where, ""};
  VisitSections(copy, checker);
  CrossChecks(*this, where);
}

RunConfig ParseConfig(const std::string& yaml_text, const std::string& where) {
  Reader r{where, {}, nullptr, {}, {}, {}};
  // Strict YAML (common/core/strict_yaml.h): one document, unique plain keys, bounded size.
  r.root.reset(yaml::Parse(yaml_text, where).root);
  if (r.root.IsNull()) r.root.reset(YAML::Node(YAML::NodeType::Map));
  if (!r.root.IsMap()) throw Error(where + ": expected a mapping of sections (run, objective, synthesize, enumerate, train, race, single)");
  RunConfig c;
  VisitSections(c, r);
  r.known_sections.emplace_back("train");
  if (const YAML::Node t = static_cast<const YAML::Node&>(r.root)["train"]; t) {
    YAML::Node only(YAML::NodeType::Map);
    only["train"] = t;
    YAML::Emitter e;
    e << only;
    c.train = ParseTrainConfig(e.c_str(), where);
  }
  for (const auto& kv : r.root) {
    const std::string name = kv.first.as<std::string>();
    bool ok = false;
    std::string list;
    for (const std::string& k : r.known_sections) {
      ok = ok || k == name;
      list += (list.empty() ? "" : ", ") + k;
    }
    if (!ok) throw Error(where + ": unknown section '" + yaml::Quote(name) + "' (known: " + list + ")");
  }
  CrossChecks(c, where);
  return c;
}

RunConfig LoadConfig(const std::filesystem::path& path) {
  // A regular file only: a directory is refused (it used to read as an empty file, i.e. the
  // paper's defaults), a FIFO does not block.
  return ParseConfig(ReadRegularFile(path, "config file", yaml::kMaxYamlBytes), path.string());
}

TrainConfig LoadTrainConfig(const std::filesystem::path& path) { return LoadConfig(path).train; }

std::string ToYaml(const RunConfig& config) {
  RunConfig copy = config;
  Writer w;
  w.out = "# GTOS effective run configuration (canonical form; its SHA-256 is in config.sha256)\n";
  VisitSections(copy, w);
  return w.out + ToYaml(config.train);
}

std::string ConfigHash(const RunConfig& config) { return io::Sha256Hex(ToYaml(config)); }

std::string DefaultRunId(const RunConfig& config, const std::filesystem::path& run_dir) {
  std::string abs = std::filesystem::absolute(run_dir).lexically_normal().string();
  while (abs.size() > 1 && abs.back() == '/') abs.pop_back();  // "runs/q/" and "runs/q" are one run
  return io::Sha256Hex(ConfigHash(config) + "\n" + abs).substr(0, 16);
}

namespace {
// The path without trailing separators and "." components ("a/b/", "a/b//" and "a/b/." are "a/b";
// ".." is left alone: through a symlink it is not the lexical parent).
std::filesystem::path WithoutTrailingSlash(const std::filesystem::path& p) {
  std::string s = p.string();
  for (;;) {
    if (s.size() > 1 && s.back() == '/') s.pop_back();
    else if (s.size() > 2 && s.ends_with("/.")) s.resize(s.size() - 2);
    else break;
  }
  return s;
}
}  // namespace

std::string TrackFolderName(const std::string& track) {
  const std::filesystem::path p = WithoutTrailingSlash(track);
  std::string name = p.filename().string();
  if (name.empty() || name == "." || name == "..") {  // ".", "..", "/": the folder it names
    std::error_code ec;
    const std::filesystem::path c = std::filesystem::weakly_canonical(std::filesystem::absolute(p), ec);
    if (!ec) name = WithoutTrailingSlash(c).filename().string();
  }
  return name;
}

std::filesystem::path ResolveTrack(const std::string& track, const std::filesystem::path& deploy_dir) {
  const std::filesystem::path p = WithoutTrailingSlash(track);
  std::error_code ec;
  if (!track.empty() && std::filesystem::is_directory(p, ec)) return p;
  const std::filesystem::path shipped = WithoutTrailingSlash(deploy_dir / "tracks" / track);
  if (!track.empty() && p.is_relative() && std::filesystem::is_directory(shipped, ec)) return shipped;
  throw Error("run.track = '" + track + "': no such folder, nor a shipped track under " +
              (deploy_dir / "tracks").string());
}

}  // namespace gtos::config
