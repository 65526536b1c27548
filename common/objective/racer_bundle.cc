#include "common/objective/racer_bundle.h"

#include <cstdio>
#include <cstdlib>
#include <cstring>

#include <nlohmann/json.hpp>

#include "common/core/csv.h"
#include "common/core/error.h"
#include "common/io/atomic_file.h"
#include "common/io/bytes.h"
#include "common/io/json_file.h"
#include "common/io/safe_path.h"
#include "common/io/sha256.h"
#include "common/opt/exact_json.h"

namespace gtos::objective {
namespace ej = opt::exact_json;
using nlohmann::json;

namespace {

json Ids(const std::vector<int>& ids) { return ids; }

// The bundle's header, read field by field with the bundle named in every message and every value
// held to a range that means something (issue 25): a forged or damaged bundle is refused on load,
// never raced with a subnormal scale, a zero LiDAR rate or a segment of 2^1000 s.
class HeaderReader {
 public:
  explicit HeaderReader(std::string where) : where_(std::move(where)) {}

  [[noreturn]] void Fail(const std::string& field, const std::string& what) const {
    throw Error(where_ + ": header field '" + field + "' " + what);
  }
  const json& Get(const json& obj, const std::string& key, const std::string& field) const {
    if (!obj.is_object() || !obj.contains(key)) Fail(field, "is missing (not a racer bundle of this version of gtos)");
    return obj.at(key);
  }
  std::string String(const json& j, const std::string& field) const {
    if (!j.is_string()) Fail(field, "must be a string");
    return j.get<std::string>();
  }
  // An exact double (a hex-float string) in [lo, hi].
  double Number(const json& j, const std::string& field, double lo, double hi, const char* what) const {
    if (!j.is_string()) Fail(field, "must be a hex-float string (e.g. \"0x1p+0\")");
    const std::string t = j.get<std::string>();
    char* end = nullptr;
    const double x = std::strtod(t.c_str(), &end);
    if (t.empty() || end != t.c_str() + t.size()) Fail(field, "= \"" + io::PrintableName(t) + "\" is not a number");
    if (!(x >= lo && x <= hi)) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "= %.17g is outside [%g, %g] (%s)", x, lo, hi, what);
      Fail(field, buf);
    }
    return x;
  }
  std::int64_t Int(const json& j, const std::string& field, std::int64_t lo, std::int64_t hi, const char* what) const {
    if (!j.is_number_integer()) Fail(field, "must be an integer");
    if (j.is_number_unsigned() && j.get<std::uint64_t>() > static_cast<std::uint64_t>(hi)) {
      Fail(field, "= " + j.dump() + " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "] (" + what + ")");
    }
    const std::int64_t v = j.get<std::int64_t>();
    if (v < lo || v > hi) {
      Fail(field, "= " + std::to_string(v) + " is outside [" + std::to_string(lo) + ", " + std::to_string(hi) + "] (" +
                      what + ")");
    }
    return v;
  }
  const json& Array(const json& j, const std::string& field, std::size_t min, std::size_t max) const {
    if (!j.is_array()) Fail(field, "must be a list");
    if (j.size() < min || j.size() > max) {
      Fail(field, "has " + std::to_string(j.size()) + " entries, expected " +
                      (min == max ? std::to_string(min) : std::to_string(min) + " to " + std::to_string(max)));
    }
    return j;
  }
  std::vector<int> Ids(const json& j, const std::string& field, int n) const {
    Array(j, field, 0, static_cast<std::size_t>(n));
    std::vector<int> out;
    for (std::size_t i = 0; i < j.size(); ++i) {
      const int id = static_cast<int>(Int(j[i], field + "[" + std::to_string(i) + "]", 0, n - 1, "an id of the population"));
      if (!out.empty() && id <= out.back()) Fail(field, "must ascend without repeats");
      out.push_back(id);
    }
    return out;
  }
  const std::string& where() const { return where_; }

 private:
  std::string where_;
};

// A run id as the coordinator makes them: 1-64 of letters, digits, '.', '-', '_'.
bool IsRunId(const std::string& s) {
  if (s.empty() || s.size() > 64) return false;
  for (const char c : s) {
    if (!((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' || c == '-' || c == '_')) {
      return false;
    }
  }
  return true;
}

constexpr std::size_t kMaxPopulation = 1000000;

}  // namespace

bool RacerBundle::operator==(const RacerBundle& o) const {
  if (run_id != o.run_id || space != o.space || model_file != o.model_file) return false;
  if (race.game.num_segments != o.race.game.num_segments || race.game.num_objectives != o.race.game.num_objectives ||
      race.game.step != o.race.game.step || race.game.horizon_s != o.race.game.horizon_s || race.features != o.race.features ||
      race.decisions != o.race.decisions || race.population_segment_s != o.race.population_segment_s ||
      race.rollout.lidar_hz != o.race.rollout.lidar_hz || race.rollout.tau_max != o.race.rollout.tau_max) {
    return false;
  }
  const auto& a = population.archive.records();
  const auto& b = o.population.archive.records();
  if (a.size() != b.size() || population.pareto != o.population.pareto ||
      population.near_optimal != o.population.near_optimal) {
    return false;
  }
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].theta != b[i].theta || a[i].v != b[i].v || a[i].generation != b[i].generation || a[i].index != b[i].index ||
        a[i].crash_rate != b[i].crash_rate || a[i].overtake_rate != b[i].overtake_rate) {
      return false;
    }
  }
  return true;
}

std::string EncodeRacerBundle(const RacerBundle& b) {
  const game::FeatureLayout layout(b.race.game, b.race.features);
  json theta = json::array(), v = json::array(), gen = json::array(), idx = json::array(), crash = json::array(),
       over = json::array();
  for (const opt::GenomeRecord& r : b.population.archive.records()) {
    theta.push_back(ej::Doubles(r.theta));
    v.push_back(ej::Doubles({r.v[0], r.v[1]}));
    gen.push_back(r.generation);
    idx.push_back(r.index);
    crash.push_back(ej::Double(r.crash_rate));
    over.push_back(ej::Double(r.overtake_rate));
  }
  const json header = {
      {"format", "gtos-racer"},
      {"run_id", b.run_id},
      {"game",
       {{"num_segments", b.race.game.num_segments},
        {"num_objectives", b.race.game.num_objectives},
        {"step", ej::Double(b.race.game.step)},
        {"horizon_s", ej::Double(b.race.game.horizon_s)}}},
      {"features", game::FeatureKindName(b.race.features)},
      {"feature_names", layout.Names()},
      {"layout_hash", nn::FeatureLayoutHash(layout.Names())},
      {"decisions", b.race.decisions},
      {"population_segment_s", ej::Double(b.race.population_segment_s)},
      {"lidar_hz", ej::Double(b.race.rollout.lidar_hz)},
      {"tau_max_s", ej::Double(b.race.rollout.tau_max)},
      {"space",
       {{"units", UnitsName(b.space.units)},
        {"inverse_over", InverseOverName(b.space.inverse_over)},
        {"scale", {ej::Double(b.space.scale.agg), ej::Double(b.space.scale.res)}}}},
      {"population",
       {{"theta", theta}, {"v", v}, {"generation", gen}, {"index", idx}, {"crash_rate", crash}, {"overtake_rate", over}}},
      {"pareto", Ids(b.population.pareto)},
      {"near_optimal", Ids(b.population.near_optimal)},
      {"model_sha256", io::Sha256Hex(b.model_file)}};
  const std::string text = header.dump();
  io::ByteWriter w;
  for (const char c : kRacerMagic) w.Put<char>(c);
  w.Put<std::uint32_t>(kRacerFormatVersion);
  w.PutString(text);
  w.PutString(b.model_file);
  std::string out = w.Take();
  out += io::Sha256Hex(out);
  return out;
}

RacerBundle DecodeRacerBundle(std::string_view bytes, const std::string& where) {
  const std::string fix = " (a racer bundle from the train stage: RUN_DIR/model/racer.gtosracer or `gtos pull-model --name racer`)";
  if (bytes.size() < 8 + 4 + 8 + 8 + 64) throw Error(where + ": too short for a racer bundle" + fix);
  if (std::memcmp(bytes.data(), kRacerMagic, 8) != 0) throw Error(where + ": not a racer bundle (bad magic)" + fix);
  const std::string_view body = bytes.substr(0, bytes.size() - 64);
  if (io::Sha256Hex(body) != bytes.substr(bytes.size() - 64)) {
    throw Error(where + ": the racer bundle's checksum does not match (the file is damaged or truncated)");
  }
  io::ByteReader r(body.substr(8), where);
  const auto version = r.Get<std::uint32_t>();
  if (version != kRacerFormatVersion) {
    throw Error(where + ": racer bundle format " + std::to_string(version) + ", this build reads " +
                std::to_string(kRacerFormatVersion));
  }
  const std::string text = r.GetString();
  RacerBundle b;
  b.model_file = r.GetString();
  r.ExpectEnd();
  json h;
  try {  // one JSON object, no key twice, nested at most 64 deep
    h = io::ParseJsonStrict(text, where + " (its header)");
  } catch (const Error& e) {
    throw Error(std::string(e.what()) + "; the racer bundle's header is damaged or forged");
  }
  if (!h.is_object() || !h.contains("format") || h["format"] != "gtos-racer") {
    throw Error(where + ": the racer bundle's header is not a gtos-racer JSON object");
  }
  const HeaderReader in(where);
  b.run_id = in.String(in.Get(h, "run_id", "run_id"), "run_id");
  if (!IsRunId(b.run_id)) in.Fail("run_id", "= '" + io::PrintableName(b.run_id) + "' is not a run id (1-64 letters, digits, '.', '-', '_')");
  const json& g = in.Get(h, "game", "game");
  b.race.game.num_segments = static_cast<int>(in.Int(in.Get(g, "num_segments", "game.num_segments"), "game.num_segments", 2, 6,
                                                     "the game's segments m, as enumerate.segments"));
  b.race.game.num_objectives = static_cast<int>(in.Int(in.Get(g, "num_objectives", "game.num_objectives"),
                                                       "game.num_objectives", 2, 2, "the Objective Space has 2 axes"));
  b.race.game.step = in.Number(in.Get(g, "step", "game.step"), "game.step", 1e-6, 1000.0, "the step epsilon, as enumerate.step");
  b.race.game.horizon_s = in.Number(in.Get(g, "horizon_s", "game.horizon_s"), "game.horizon_s", 0.1, 3600.0,
                                    "the game's horizon T in s, as enumerate.horizon_s");
  try {
    b.race.game.Validate();
  } catch (const Error& e) {
    throw Error(where + ": header field " + e.what());
  }
  b.race.features = game::ParseFeatureKind(in.String(in.Get(h, "features", "features"), "features"), where + ": header field 'features'");
  b.race.decisions = static_cast<int>(in.Int(in.Get(h, "decisions", "decisions"), "decisions", 1, b.race.game.num_segments,
                                             "decisions per race, 1 to the game's segments m"));
  b.race.population_segment_s = in.Number(in.Get(h, "population_segment_s", "population_segment_s"), "population_segment_s",
                                          0.1, 600.0, "seconds, as synthesize.segment_s");
  b.race.rollout.lidar_hz = in.Number(in.Get(h, "lidar_hz", "lidar_hz"), "lidar_hz", 1.0, 100.0, "Hz, as enumerate.lidar_hz");
  b.race.rollout.tau_max = in.Number(in.Get(h, "tau_max_s", "tau_max_s"), "tau_max_s", 0.1, 100.0, "seconds, as synthesize.tau_max_s");
  const json& s = in.Get(h, "space", "space");
  b.space.units = ParseUnits(in.String(in.Get(s, "units", "space.units"), "space.units"), where + ": header field 'space.units'");
  b.space.inverse_over = ParseInverseOver(in.String(in.Get(s, "inverse_over", "space.inverse_over"), "space.inverse_over"),
                                          where + ": header field 'space.inverse_over'");
  const json& scale = in.Array(in.Get(s, "scale", "space.scale"), "space.scale", 2, 2);
  if (b.space.units == Units::kRaw) {
    b.space.scale = {in.Number(scale[0], "space.scale[0]", 1.0, 1.0, "raw units have the scale 1"),
                     in.Number(scale[1], "space.scale[1]", 1.0, 1.0, "raw units have the scale 1")};
  } else {
    b.space.scale = {in.Number(scale[0], "space.scale[0]", 1e-6, 1e6, "the spread of f_agg in metres"),
                     in.Number(scale[1], "space.scale[1]", 1e-6, 1e6, "the spread of f_res in seconds")};
  }
  const json& p = in.Get(h, "population", "population");
  const json& theta = in.Array(in.Get(p, "theta", "population.theta"), "population.theta", 1, kMaxPopulation);
  const std::size_t n = theta.size();
  const json& v = in.Array(in.Get(p, "v", "population.v"), "population.v", n, n);
  const json& gen = in.Array(in.Get(p, "generation", "population.generation"), "population.generation", n, n);
  const json& idx = in.Array(in.Get(p, "index", "population.index"), "population.index", n, n);
  const json& crash = in.Array(in.Get(p, "crash_rate", "population.crash_rate"), "population.crash_rate", n, n);
  const json& over = in.Array(in.Get(p, "overtake_rate", "population.overtake_rate"), "population.overtake_rate", n, n);
  for (std::size_t i = 0; i < n; ++i) {
    std::string at = "[";  // (built in steps: GCC 12 warns falsely on "[" + to_string + "]")
    at += std::to_string(i);
    at += ']';
    opt::GenomeRecord rec;
    const json& th = in.Array(theta[i], "population.theta" + at, AgentParams::kDim, AgentParams::kDim);
    for (int k = 0; k < AgentParams::kDim; ++k) {
      rec.theta.push_back(in.Number(th[static_cast<std::size_t>(k)], "population.theta" + at + "[" + std::to_string(k) + "]",
                                    AgentParams::Lower(k), AgentParams::Upper(k), "the planner's box"));
    }
    const json& vi = in.Array(v[i], "population.v" + at, 2, 2);
    rec.v = {in.Number(vi[0], "population.v" + at + "[0]", -1e9, 1e9, "f_agg in metres"),
             in.Number(vi[1], "population.v" + at + "[1]", -1e9, 1e9, "f_res in seconds")};
    rec.generation = static_cast<int>(in.Int(gen[i], "population.generation" + at, 0, 1000000, "a generation"));
    rec.index = static_cast<int>(in.Int(idx[i], "population.index" + at, 0, 1000000, "an index in its generation"));
    rec.crash_rate = in.Number(crash[i], "population.crash_rate" + at, 0.0, 1.0, "a rate");
    rec.overtake_rate = in.Number(over[i], "population.overtake_rate" + at, 0.0, 1.0, "a rate");
    b.population.archive.Add(std::move(rec));
  }
  const int np = b.population.archive.size();
  b.population.pareto = in.Ids(in.Get(h, "pareto", "pareto"), "pareto", np);
  b.population.near_optimal = in.Ids(in.Get(h, "near_optimal", "near_optimal"), "near_optimal", np);
  if (b.space.inverse_over == InverseOver::kNearOptimal && b.population.near_optimal.empty()) {
    in.Fail("near_optimal", "is empty, and the racer's F^-1 inverts over it (space.inverse_over = near_optimal)");
  }
  // The layout the header names is the one the game shape gives, and the model's.
  const game::FeatureLayout layout(b.race.game, b.race.features);
  if (in.Get(h, "feature_names", "feature_names") != json(layout.Names()) ||
      in.String(in.Get(h, "layout_hash", "layout_hash"), "layout_hash") != nn::FeatureLayoutHash(layout.Names())) {
    throw Error(where + ": the header's feature layout is not the game's");
  }
  if (in.String(in.Get(h, "model_sha256", "model_sha256"), "model_sha256") != io::Sha256Hex(b.model_file)) {
    throw Error(where + ": the model inside the bundle does not match its recorded SHA-256");
  }
  const nn::MlpModel m = nn::DecodeModel(b.model_file, where + " (its model)", nn::FeatureLayoutHash(layout.Names()));
  if (m.spec.inputs() != layout.size()) throw Error(where + ": the model's input width is not the layout's");
  if (m.spec.outputs() != 1) throw Error(where + ": the model has " + std::to_string(m.spec.outputs()) + " outputs, a regret model 1");
  try {
    ObjectiveSpace check(&b.population, b.space);  // the inverse set and scales once more, as the racer builds them
    (void)check;
  } catch (const Error& e) {
    throw Error(where + ": " + e.what());
  }
  return b;
}

std::string SaveRacerBundle(const std::filesystem::path& path, const RacerBundle& bundle) {
  const std::string bytes = EncodeRacerBundle(bundle);
  io::WriteFileAtomic(path, bytes);
  return io::Sha256Hex(bytes);
}

RacerBundle LoadRacerBundle(const std::filesystem::path& path) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw Error(path.string() + ": racer bundle not found (not a regular file)");
  return DecodeRacerBundle(ReadRegularFile(path, "racer bundle"), path.string());  // bounded, never a FIFO
}

Racer::Racer(RacerBundle bundle)
    : bundle_(std::move(bundle)),
      space_(&bundle_.population, bundle_.space),
      model_(nn::DecodeModel(bundle_.model_file, "racer bundle", "")),
      predictor_(model_, bundle_.race.game.num_actions()) {}

game::ObjectivePoint Racer::ParetoStart(int index) const {
  const auto& pf = bundle_.population.pareto;
  if (pf.empty()) return space_.V(space_.inverse_ids().front());
  const auto n = static_cast<int>(pf.size());
  return space_.V(pf[static_cast<std::size_t>(((index % n) + n) % n)]);
}

}  // namespace gtos::objective
