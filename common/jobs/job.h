// Jobs and tasks: the unit of distribution (docs/processes.md#jobs-and-tasks). A stage hands a
// JobExecutor (runtime.h)
// one job — a kind, a spec (JSON text) and content-addressed asset files — and the encoded
// payloads of its tasks; it gets back one encoded result per task, in task order. A result is a
// pure function of (kind, spec, assets, payload), so the in-process executor (threads) and the
// DDS executor (workers on any hosts) return the same bytes.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace gtos::jobs {

// The results-semantics version of this build: what a task's result means for given inputs.
// Bump it with any change that gives another result for the same kind, spec, assets and
// payload (the simulator, the planner, a task's codec, ...): the coordinator's job store keys
// every stored result by it and never reuses a result stored under another version
// (coordinator/job_store.h). The golden hashes (tests/data/pipeline_hashes.txt) record the
// version they were made with, and recording new ones without bumping it is refused.
inline constexpr int kResultsSemanticsVersion = 1;

struct AssetFile {
  std::string name;                 // relative path in the job's folder, e.g. "track/Spielberg/Spielberg_map.png"
  std::string sha256;               // hex of the content
  std::filesystem::path source;     // where the coordinator reads it (not sent)
};

// Every regular file of a track folder, named "track/<folder name>/<file>", sorted by name.
std::vector<AssetFile> TrackAssets(const std::filesystem::path& dir);
AssetFile FileAsset(const std::string& name, const std::filesystem::path& source);

struct JobSpec {
  std::string job_id;   // "<run_id>/<stage>/<batch>", unique per run and batch
  std::string run_id;
  std::string kind;     // a registered task kind (runtime.h)
  std::string spec;     // JSON text (canonical: the same job gives the same bytes)
  std::vector<AssetFile> assets;
};

// "<name> <sha256>" lines of the job's assets, in the job's order: what a job's inputs beyond its
// spec are (the job store keys results by them; a change names the asset).
std::string AssetListText(const JobSpec& job);
// What differs between two AssetListText()s, in words ("asset 'population.csv' changed, asset
// 'x' is new"), at most `shown` items and a count of the rest; "" when they are the same.
std::string AssetChanges(const std::string& was, const std::string& now, std::size_t shown = 3);

// Where a job's assets are in this process: the coordinator's sources, or a worker's cache
// folder (root / name).
class AssetLocator {
 public:
  explicit AssetLocator(std::filesystem::path root) : root_(std::move(root)) {}
  explicit AssetLocator(const std::vector<AssetFile>& sources);
  std::filesystem::path File(const std::string& name) const;
  // The folder of a group of assets ("track/Spielberg"): root / prefix, or the common source folder.
  std::filesystem::path Dir(const std::string& prefix) const;

 private:
  std::filesystem::path root_;
  std::map<std::string, std::filesystem::path> sources_;
};

// A stage's job over a track and the run's population: id "<run_id>/<stage>/0", the track
// folder's files and population.csv as assets. *track_name gets the track's asset folder
// ("track/<name>"), which the spec names for the workers' AssetLocator::Dir.
JobSpec TrackPopulationJob(const std::string& run_id, const std::string& stage, const std::string& kind,
                           const std::filesystem::path& track_dir, const std::filesystem::path& population_csv,
                           std::string* track_name);

}  // namespace gtos::jobs
