#include "common/jobs/job.h"

#include <algorithm>
#include <map>
#include <vector>

#include "common/core/error.h"
#include "common/io/sha256.h"

namespace gtos::jobs {
namespace fs = std::filesystem;

// ---- assets ----

AssetFile FileAsset(const std::string& name, const fs::path& source) {
  std::error_code ec;
  if (!fs::is_regular_file(source, ec)) throw Error(source.string() + ": asset file not found");
  return AssetFile{name, io::Sha256File(source), source};
}

std::vector<AssetFile> TrackAssets(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw Error(dir.string() + ": track folder not found");
  std::string folder = fs::absolute(dir).lexically_normal().string();
  while (!folder.empty() && folder.back() == '/') folder.pop_back();
  const std::string name = fs::path(folder).filename().string();
  std::vector<AssetFile> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    out.push_back(FileAsset("track/" + name + "/" + e.path().filename().string(), e.path()));
  }
  std::sort(out.begin(), out.end(), [](const AssetFile& a, const AssetFile& b) { return a.name < b.name; });
  if (out.empty()) throw Error(dir.string() + ": track folder has no files");
  return out;
}

AssetLocator::AssetLocator(const std::vector<AssetFile>& sources) {
  for (const AssetFile& a : sources) sources_[a.name] = a.source;
}

fs::path AssetLocator::File(const std::string& name) const {
  if (sources_.empty()) return root_ / name;
  const auto it = sources_.find(name);
  if (it == sources_.end()) throw Error("job asset '" + name + "' is not part of the job");
  return it->second;
}

fs::path AssetLocator::Dir(const std::string& prefix) const {
  if (sources_.empty()) return root_ / prefix;
  const std::string p = prefix + "/";
  for (const auto& [name, src] : sources_) {
    if (name.rfind(p, 0) == 0) return src.parent_path();
  }
  throw Error("job assets hold no folder '" + prefix + "'");
}

std::string AssetListText(const JobSpec& job) {
  std::string out;
  for (const AssetFile& a : job.assets) out += a.name + " " + a.sha256 + "\n";
  return out;
}

namespace {
std::map<std::string, std::string> AssetMap(const std::string& text) {
  std::map<std::string, std::string> out;
  std::size_t i = 0;
  while (i < text.size()) {
    std::size_t e = text.find('\n', i);
    if (e == std::string::npos) e = text.size();
    const std::string line = text.substr(i, e - i);
    const std::size_t sp = line.rfind(' ');
    if (sp != std::string::npos) out[line.substr(0, sp)] = line.substr(sp + 1);
    i = e + 1;
  }
  return out;
}
}  // namespace

std::string AssetChanges(const std::string& was, const std::string& now, std::size_t shown) {
  const auto a = AssetMap(was), b = AssetMap(now);
  std::vector<std::string> what;
  for (const auto& [name, sha] : b) {
    const auto it = a.find(name);
    if (it == a.end()) what.push_back("asset '" + name + "' is new");
    else if (it->second != sha) what.push_back("asset '" + name + "' changed");
  }
  for (const auto& [name, sha] : a) {
    if (!b.count(name)) what.push_back("asset '" + name + "' is gone");
  }
  std::string out;
  for (std::size_t i = 0; i < what.size() && i < shown; ++i) out += (i ? ", " : "") + what[i];
  if (what.size() > shown) out += " and " + std::to_string(what.size() - shown) + " more";
  return out;
}

JobSpec TrackPopulationJob(const std::string& run_id, const std::string& stage, const std::string& kind,
                           const fs::path& track_dir, const fs::path& population_csv,
                           std::string* track_name) {
  JobSpec job;
  job.run_id = run_id;
  job.job_id = run_id + "/" + stage + "/0";
  job.kind = kind;
  job.assets = TrackAssets(track_dir);
  const std::string first = job.assets.front().name;
  *track_name = first.substr(0, first.rfind('/'));
  job.assets.push_back(FileAsset("population.csv", population_csv));
  return job;
}

}  // namespace gtos::jobs
