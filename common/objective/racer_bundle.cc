#include "common/objective/racer_bundle.h"

#include <cstring>

#include <nlohmann/json.hpp>

#include "common/core/csv.h"
#include "common/core/error.h"
#include "common/io/atomic_file.h"
#include "common/io/bytes.h"
#include "common/io/sha256.h"
#include "common/opt/exact_json.h"

namespace gtos::objective {
namespace ej = opt::exact_json;
using nlohmann::json;

namespace {

json Ids(const std::vector<int>& ids) { return ids; }

std::vector<int> ReadIds(const json& j, const char* field, int n, const std::string& where) {
  if (!j.is_array()) throw Error(where + ": header field '" + field + "' must be a list of ids");
  std::vector<int> out;
  for (const json& x : j) {
    if (!x.is_number_integer() || x.get<long long>() < 0 || x.get<long long>() >= n) {
      throw Error(where + ": header field '" + field + "' holds an id outside the population of " + std::to_string(n));
    }
    const int id = x.get<int>();
    if (!out.empty() && id <= out.back()) throw Error(where + ": header field '" + field + "' must ascend");
    out.push_back(id);
  }
  return out;
}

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
  const json h = json::parse(text, nullptr, false);
  if (h.is_discarded() || !h.is_object() || h.value("format", "") != "gtos-racer") {
    throw Error(where + ": the racer bundle's header is not a gtos-racer JSON object");
  }
  try {
    b.run_id = ej::Field(h, "run_id", where).get<std::string>();
    const json& g = ej::Field(h, "game", where);
    b.race.game.num_segments = static_cast<int>(ej::ReadInt(ej::Field(g, "num_segments", where), "game.num_segments"));
    b.race.game.num_objectives = static_cast<int>(ej::ReadInt(ej::Field(g, "num_objectives", where), "game.num_objectives"));
    b.race.game.step = ej::ReadDouble(ej::Field(g, "step", where), "game.step");
    b.race.game.horizon_s = ej::ReadDouble(ej::Field(g, "horizon_s", where), "game.horizon_s");
    b.race.game.Validate();
    b.race.features = game::ParseFeatureKind(ej::Field(h, "features", where).get<std::string>(), where);
    b.race.decisions = static_cast<int>(ej::ReadInt(ej::Field(h, "decisions", where), "decisions"));
    b.race.population_segment_s = ej::ReadDouble(ej::Field(h, "population_segment_s", where), "population_segment_s");
    b.race.rollout.lidar_hz = ej::ReadDouble(ej::Field(h, "lidar_hz", where), "lidar_hz");
    b.race.rollout.tau_max = ej::ReadDouble(ej::Field(h, "tau_max_s", where), "tau_max_s");
    const json& s = ej::Field(h, "space", where);
    b.space.units = ParseUnits(ej::Field(s, "units", where).get<std::string>(), where);
    b.space.inverse_over = ParseInverseOver(ej::Field(s, "inverse_over", where).get<std::string>(), where);
    const std::vector<double> scale = ej::ReadDoubles(ej::Field(s, "scale", where), "space.scale");
    if (scale.size() != 2) throw Error(where + ": space.scale must have 2 entries");
    b.space.scale = {scale[0], scale[1]};
    const json& p = ej::Field(h, "population", where);
    const json& theta = ej::Field(p, "theta", where);
    const json& v = ej::Field(p, "v", where);
    const json& gen = ej::Field(p, "generation", where);
    const json& idx = ej::Field(p, "index", where);
    const json& crash = ej::Field(p, "crash_rate", where);
    const json& over = ej::Field(p, "overtake_rate", where);
    if (!theta.is_array() || !v.is_array() || !gen.is_array() || !idx.is_array() || !crash.is_array() ||
        !over.is_array() || v.size() != theta.size() || gen.size() != theta.size() || idx.size() != theta.size() ||
        crash.size() != theta.size() || over.size() != theta.size() || theta.empty()) {
      throw Error(where + ": the population's columns must be non-empty lists of one length");
    }
    for (std::size_t i = 0; i < theta.size(); ++i) {
      opt::GenomeRecord rec;
      rec.theta = ej::ReadDoubles(theta[i], "population.theta");
      const std::vector<double> vi = ej::ReadDoubles(v[i], "population.v");
      if (rec.theta.size() != static_cast<std::size_t>(AgentParams::kDim) || vi.size() != 2) {
        throw Error(where + ": population record " + std::to_string(i) + " has the wrong length");
      }
      for (int k = 0; k < AgentParams::kDim; ++k) {
        const double x = rec.theta[static_cast<std::size_t>(k)];
        if (!(x >= AgentParams::Lower(k) && x <= AgentParams::Upper(k))) {
          throw Error(where + ": population record " + std::to_string(i) + " has θ outside the planner's box");
        }
      }
      rec.v = {vi[0], vi[1]};
      rec.generation = static_cast<int>(ej::ReadInt(gen[i], "population.generation"));
      rec.index = static_cast<int>(ej::ReadInt(idx[i], "population.index"));
      rec.crash_rate = ej::ReadDouble(crash[i], "population.crash_rate");
      rec.overtake_rate = ej::ReadDouble(over[i], "population.overtake_rate");
      b.population.archive.Add(std::move(rec));
    }
    const int n = b.population.archive.size();
    b.population.pareto = ReadIds(ej::Field(h, "pareto", where), "pareto", n, where);
    b.population.near_optimal = ReadIds(ej::Field(h, "near_optimal", where), "near_optimal", n, where);
    // The layout the header names is the one the game shape gives, and the model's.
    const game::FeatureLayout layout(b.race.game, b.race.features);
    if (ej::Field(h, "feature_names", where) != json(layout.Names()) ||
        ej::Field(h, "layout_hash", where).get<std::string>() != nn::FeatureLayoutHash(layout.Names())) {
      throw Error(where + ": the header's feature layout is not the game's");
    }
    if (ej::Field(h, "model_sha256", where).get<std::string>() != io::Sha256Hex(b.model_file)) {
      throw Error(where + ": the model inside the bundle does not match its recorded SHA-256");
    }
    const nn::MlpModel m = nn::DecodeModel(b.model_file, where + " (its model)", nn::FeatureLayoutHash(layout.Names()));
    if (m.spec.inputs() != layout.size()) throw Error(where + ": the model's input width is not the layout's");
    ObjectiveSpace check(&b.population, b.space);  // an empty inverse set, bad scales: refused here
    (void)check;
    OnlineRaceConfig probe = b.race;
    if (probe.Decisions() < 1 || probe.Decisions() > b.race.game.num_segments) {
      throw Error(where + ": decisions " + std::to_string(b.race.decisions) + " outside 1 .. m");
    }
  } catch (const nlohmann::json::exception& e) {
    throw Error(where + ": the racer bundle's header has a field of the wrong type (" + e.what() + ")");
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
  return DecodeRacerBundle(ReadFileText(path), path.string());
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
