#include "common/objective/population_file.h"

#include <cstdio>
#include <string>

#include "common/core/csv.h"
#include "common/core/error.h"
#include "common/io/atomic_file.h"
#include "common/planner/agent.h"

namespace gtos::objective {
namespace fs = std::filesystem;

namespace {

constexpr const char* kFlagColumns[] = {"p_pf", "p_no", "p_dpp1", "p_dpp2", "p_dpp3", "p_dpp4"};

}  // namespace

void WritePopulationCsv(const fs::path& path, const opt::Archive& archive, const opt::PopulationSets& sets) {
  const int n = archive.size();
  // p_dpp3 / p_dpp4 (the evaluation subsets) only when the sets have them.
  const std::size_t flags = sets.dpp.size() > 2 ? 6 : 4;
  std::vector<std::vector<char>> f(6, std::vector<char>(static_cast<std::size_t>(n), 0));
  for (int i : sets.pareto) f[0][static_cast<std::size_t>(i)] = 1;
  for (int i : sets.near_optimal) f[1][static_cast<std::size_t>(i)] = 1;
  for (std::size_t s = 0; s < sets.dpp.size() && s < 4; ++s) {
    for (int i : sets.dpp[s]) f[2 + s][static_cast<std::size_t>(i)] = 1;
  }
  std::string out = "id,generation,index";
  for (const char* name : AgentParams::kNames) out += std::string(",") + name;
  out += ",f_agg_m,f_res_s,crash_rate,overtake_rate";
  for (std::size_t c = 0; c < flags; ++c) out += std::string(",") + kFlagColumns[c];
  out += "\n";
  for (int i = 0; i < n; ++i) {
    const opt::GenomeRecord& r = archive[i];
    out += std::to_string(i) + "," + std::to_string(r.generation) + "," + std::to_string(r.index);
    for (double t : r.theta) out.append(",").append(FormatExact(t));
    for (double x : {r.v[0], r.v[1], r.crash_rate, r.overtake_rate}) out.append(",").append(FormatExact(x));
    const std::size_t k = static_cast<std::size_t>(i);
    for (std::size_t c = 0; c < flags; ++c) out += f[c][k] ? ",1" : ",0";
    out += "\n";
  }
  io::WriteFileAtomic(path, out);
}

Population ReadPopulation(const fs::path& csv) {
  std::error_code ec;
  if (!fs::is_regular_file(csv, ec)) {
    throw Error(csv.string() + ": not found (run the synthesize stage first: --stages synthesize,enumerate)");
  }
  CsvOptions o;
  o.header_row = true;
  const NumericTable t = ReadNumericCsv(csv, o);
  const std::size_t c_id = t.Column("id"), c_gen = t.Column("generation"), c_index = t.Column("index");
  std::size_t c_theta[AgentParams::kDim];
  for (int k = 0; k < AgentParams::kDim; ++k) c_theta[k] = t.Column(AgentParams::kNames[static_cast<std::size_t>(k)]);
  const std::size_t c_agg = t.Column("f_agg_m"), c_res = t.Column("f_res_s"), c_crash = t.Column("crash_rate"),
                    c_over = t.Column("overtake_rate");
  // p_dpp3 / p_dpp4 are optional (a run without evaluation subsets).
  const bool eval_sets = t.HasColumn("p_dpp3") || t.HasColumn("p_dpp4");  // then both (Column throws)
  std::vector<std::size_t> c_flag;
  for (std::size_t f = 0; f < (eval_sets ? 6u : 4u); ++f) c_flag.push_back(t.Column(kFlagColumns[f]));
  auto bad = [&](std::size_t r, const std::string& why) {
    return Error(csv.string() + ":" + std::to_string(t.line_numbers[r]) + ": " + why);
  };
  auto integer = [&](std::size_t r, std::size_t c, const char* name) {
    const double x = t.at(r, c);
    if (!(x >= 0 && x <= 1e9) || x != static_cast<double>(static_cast<long long>(x))) {
      throw bad(r, std::string(name) + " must be a non-negative integer");
    }
    return static_cast<int>(x);
  };
  Population p;
  std::vector<int>* sets[6] = {&p.pareto, &p.near_optimal, &p.dpp1, &p.dpp2, &p.dpp3, &p.dpp4};
  for (std::size_t r = 0; r < t.rows(); ++r) {
    if (integer(r, c_id, "id") != static_cast<int>(r)) throw bad(r, "ids must be 0, 1, 2, ... in row order");
    opt::GenomeRecord g;
    g.generation = integer(r, c_gen, "generation");
    g.index = integer(r, c_index, "index");
    for (int k = 0; k < AgentParams::kDim; ++k) {
      const double x = t.at(r, c_theta[k]);
      if (x < AgentParams::Lower(k) || x > AgentParams::Upper(k)) {
        throw bad(r, std::string(AgentParams::kNames[static_cast<std::size_t>(k)]) + " = " + FormatExact(x) +
                         " is outside the planner's box [" + FormatExact(AgentParams::Lower(k)) + ", " +
                         FormatExact(AgentParams::Upper(k)) + "]");
      }
      g.theta.push_back(x);
    }
    g.v = {t.at(r, c_agg), t.at(r, c_res)};
    g.crash_rate = t.at(r, c_crash);
    g.overtake_rate = t.at(r, c_over);
    const int id = static_cast<int>(p.archive.Add(g));
    for (std::size_t f = 0; f < c_flag.size(); ++f) {
      const double flag = t.at(r, c_flag[f]);
      if (flag != 0.0 && flag != 1.0) throw bad(r, std::string(kFlagColumns[f]) + " must be 0 or 1");
      if (flag == 1.0) sets[f]->push_back(id);
    }
  }
  if (p.dpp1.empty() || p.dpp2.empty()) {
    throw Error(csv.string() + ": no P_DPP1 / P_DPP2 flags set (the synthesize stage could not draw the DPP "
                "subsets: lower synthesize.dpp_size or run more generations)");
  }
  return p;
}

}  // namespace gtos::objective
