#include "common/stages/single.h"

#include <filesystem>
#include <string>

#include "common/config/section.h"
#include "common/config/stage.h"
#include "common/core/error.h"
#include "common/stages/report_text.h"

namespace gtos::stages {
namespace {

template <class V>
void VisitSingle(SingleSection& s, V& v) {
  v.Int("trials", &s.trials, 1, 100000);
  v.Int("laps", &s.laps, 1, 16);
  v.Int("egos", &s.egos, 0, 10000);
  v.Int("ppo_steps", &s.ppo_steps, 7000, 100000000);
  v.OptionalString("ppo_modes", &s.ppo_modes);
}

}  // namespace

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

}  // namespace gtos::stages

GTOS_STAGE(single) {
  using nlohmann::json;
  using stages::SingleSection;
  Stage stage;
  stage.name = "single";
  stage.summary = "Table 1: each agent alone (lattice without CFR, PPO, Frenet), success rate and 2-lap time";
  stage.section = Visited<SingleSection>(stage.name, [](auto& s, auto& v) { stages::VisitSingle(s, v); });
  stage.check = [](const RunConfig& c, const std::string& where) {
    try {
      stages::SinglePpoModes(c.Get<SingleSection>());
    } catch (const Error& err) {
      throw Error(where + ": " + err.what());
    }
  };
  stage.seed_stream = stages::kSingleSeedStream;
  stage.kinds = {{stages::kSingleTrialsKind, "worker"}, {stages::kSinglePpoKind, "trainer"}};
  // single/report.json (with the table as Markdown) as report.json's table1.
  stage.report.collect = [](const std::filesystem::path& run_dir, const RunConfig*, json& r) {
    std::error_code ec;
    const std::filesystem::path single = run_dir / "single" / "report.json";
    if (std::filesystem::is_regular_file(single, ec)) r["table1"] = stages::ReadJson(single);
  };
  // Each run's Table 1, when its single stage ran.
  stage.report.tables = [](const std::vector<json>& runs, int) {
    std::string md;
    for (const json& run : runs) {
      if (!run.contains("table1") || !run["table1"].is_object() || !run["table1"].contains("markdown") ||
          !run["table1"]["markdown"].is_string()) {
        continue;
      }
      md += "\n" + run["table1"]["markdown"].get<std::string>();
    }
    return md;
  };
  stage.updates_report = true;
  return stage;
}
