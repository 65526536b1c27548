// A run's configuration (docs/stages.md#the-run-directory, docs/layout.md#the-rules): the run-wide
// sections (run, objective) and one
// section per stage, shared by every role (the coordinator plans with it, workers rebuild a
// stage's constant model from it, the trainer reads its train: section), loaded from strict YAML
// (an unknown section or key, a wrong type or an out-of-range value is a one-line gtos::Error
// naming the file and the key), and written back into the run directory in canonical form
// (every key, defaults included) with its SHA-256.
//
//   run:        { seed, track }                     (here)
//   objective:  { units, inverse_over }             (here)
//   <stage>:    { ... }                             one per stage that declares a section, in
//                                                   the registry's order (common/config/stage.h)
// The stages' sections are their own: each stage's file in common/stages/ declares its struct
// and the one Visit function that reads, checks and writes it; a config holds one value of each,
// reached by type: config.Get<stages::RaceSection>(). Missing keys keep their defaults (the
// paper's values); the canonical file records what was used.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <typeinfo>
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

// The Objective Space's units and F⁻¹ (docs/method.md#the-objective-space,
// common/objective/space.h).
struct ObjectiveSection {
  // normalized: V = (f_agg, f_res) / a per-axis scale fixed once per run (the standard deviation
  // of generation 0's genome V), in which d_near, the DPP kernel, F⁻¹, the opponent's location,
  // the action step, the exploration bonus and the features are measured; raw: metres and
  // seconds as measured (the behaviour before the normalized space, kept for comparison).
  std::string units = "normalized";
  std::string inverse_over = "p_no";  // p_no (the paper's) | p_all: the set F⁻¹ searches
  bool operator==(const ObjectiveSection&) const = default;
};

class Section;  // section.h

struct RunConfig {
  RunSection run;
  ObjectiveSection objective;

  // Every declared stage section at its defaults.
  RunConfig();
  ~RunConfig();
  RunConfig(const RunConfig& other);
  RunConfig& operator=(const RunConfig& other);
  RunConfig(RunConfig&&) noexcept;
  RunConfig& operator=(RunConfig&&) noexcept;

  // A stage's section by its struct: config.Get<stages::EnumerateSection>().segments. Throws
  // gtos::Error when no linked stage declares that struct.
  template <class T>
  const T& Get() const {
    return *static_cast<const T*>(SectionData(typeid(T)));
  }
  template <class T>
  T& Get() {
    return *static_cast<T*>(SectionData(typeid(T)));
  }
  // The stage sections, in the canonical order (SectionNames()).
  const std::vector<std::unique_ptr<Section>>& sections() const { return sections_; }

  // Throws gtos::Error ("<where>: <section>.<key> ...") when a value is out of range.
  void Validate(const std::string& where = "config") const;
  bool operator==(const RunConfig& other) const;

 private:
  const void* SectionData(const std::type_info& type) const;
  void* SectionData(const std::type_info& type);
  std::vector<std::unique_ptr<Section>> sections_;
};

// The stage sections' names in the canonical order: the registry's order, except that a stage
// may ask to be written after the others (stage.h: Stage::section_last).
const std::vector<std::string>& SectionNames();

// Estimated peak memory of each stage that declares an estimate (bytes, by stage name), from the
// config's sizes alone (issue 18: a config whose values are each in range can multiply to tens of
// GB). Every config is checked against MemoryBudgetBytes() (train_config.h) when it is parsed or
// validated, and refused with the keys to change. Upper estimates, deliberately generous (the
// quick preset needs ~0.1 GiB by them, the paper preset ~1 GiB); each stage's own file says how
// it counts (Stage::memory).
std::map<std::string, double> EstimateMemory(const RunConfig& config);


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
