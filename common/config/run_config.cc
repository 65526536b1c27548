#include "common/config/run_config.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <typeindex>
#include <vector>

#include "common/config/section.h"
#include "common/config/stage.h"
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


// The run-wide sections, then every stage's in the canonical order.
template <class V>
void VisitCoreSections(RunConfig& c, V& v) {
  v.Section("run", [&] { VisitRun(c.run, v); });
  v.Section("objective", [&] { VisitObjective(c.objective, v); });
}

// The stages that declare a section, in the canonical order (SectionNames()).
const std::vector<const Stage*>& SectionStages() {
  static const std::vector<const Stage*> order = [] {
    std::vector<const Stage*> first, last;
    for (const Stage& s : Stages()) {
      if (s.section.make) (s.section_last ? last : first).push_back(&s);
    }
    first.insert(first.end(), last.begin(), last.end());
    return first;
  }();
  return order;
}

void CrossChecks(const RunConfig& c, const std::string& where) {
  OneOf(where, "objective.units", c.objective.units, {"normalized", "raw"});
  OneOf(where, "objective.inverse_over", c.objective.inverse_over, {"p_no", "p_all"});
  for (const Stage& s : Stages()) {
    if (s.check) s.check(c, where);
  }
  // Sizes and their products before anything is allocated (the memory budget, run_config.h).
  const double budget = MemoryBudgetBytes();
  for (const Stage& s : Stages()) {
    if (!s.memory) continue;
    const MemoryNeed m = s.memory(c);
    if (m.bytes > budget) {
      throw Error(where + ": the " + s.name + " stage of this config needs about " + BytesText(m.bytes) +
                  ", more than the memory budget of " + BytesText(budget) +
                  " ($GTOS_MEMORY_BUDGET_GIB or this host's memory); lower " + m.keys);
    }
  }
}

}  // namespace

const std::vector<std::string>& SectionNames() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> out;
    for (const Stage* s : SectionStages()) out.push_back(s->name);
    return out;
  }();
  return names;
}

RunConfig::RunConfig() {
  for (const Stage* s : SectionStages()) sections_.push_back(s->section.make());
}
RunConfig::~RunConfig() = default;
RunConfig::RunConfig(const RunConfig& other) : run(other.run), objective(other.objective) {
  for (const auto& s : other.sections_) sections_.push_back(s->Clone());
}
RunConfig& RunConfig::operator=(const RunConfig& other) {
  if (this != &other) *this = RunConfig(other);
  return *this;
}
RunConfig::RunConfig(RunConfig&&) noexcept = default;
RunConfig& RunConfig::operator=(RunConfig&&) noexcept = default;

bool RunConfig::operator==(const RunConfig& other) const {
  if (!(run == other.run) || !(objective == other.objective) || sections_.size() != other.sections_.size()) return false;
  for (std::size_t i = 0; i < sections_.size(); ++i) {
    if (!sections_[i]->Equals(*other.sections_[i])) return false;
  }
  return true;
}

const void* RunConfig::SectionData(const std::type_info& type) const {
  return const_cast<RunConfig*>(this)->SectionData(type);
}

void* RunConfig::SectionData(const std::type_info& type) {
  const std::vector<const Stage*>& order = SectionStages();
  for (std::size_t i = 0; i < order.size(); ++i) {
    if (order[i]->section.type == std::type_index(type)) return sections_[i]->Data();
  }
  throw Error(std::string("run config: no linked stage declares the section type ") + type.name());
}

std::map<std::string, double> EstimateMemory(const RunConfig& c) {
  std::map<std::string, double> out;
  for (const Stage& s : Stages()) {
    if (s.memory) out[s.name] = s.memory(c).bytes;
  }
  return out;
}

void RunConfig::Validate(const std::string& where) const {
  RunConfig copy = *this;
  Checker checker{where, ""};
  VisitCoreSections(copy, checker);
  for (const auto& s : sections_) s->Check(checker);
  CrossChecks(*this, where);
}

RunConfig ParseConfig(const std::string& yaml_text, const std::string& where) {
  Reader r{where, {}, nullptr, {}, {}, {}};
  // Strict YAML (common/core/strict_yaml.h): one document, unique plain keys, bounded size.
  r.root.reset(yaml::Parse(yaml_text, where).root);
  if (r.root.IsNull()) r.root.reset(YAML::Node(YAML::NodeType::Map));
  if (!r.root.IsMap()) throw Error(where + ": expected a mapping of sections (run, objective, " + [] {
    std::string list;
    for (const Stage& s : Stages()) {
      if (s.section.make) list += (list.empty() ? "" : ", ") + s.name;
    }
    return list;
  }() + ")");
  RunConfig c;
  VisitCoreSections(c, r);
  for (const auto& s : c.sections()) s->Read(r);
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

TrainConfig LoadTrainConfig(const std::filesystem::path& path) { return LoadConfig(path).Get<TrainConfig>(); }

std::string ToYaml(const RunConfig& config) {
  RunConfig copy = config;
  Writer w;
  w.out = "# GTOS effective run configuration (canonical form; its SHA-256 is in config.sha256)\n";
  VisitCoreSections(copy, w);
  for (const auto& s : config.sections()) s->Write(w);
  return w.out;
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
