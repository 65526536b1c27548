#include "cli/outputs.h"

#include "common/core/error.h"
#include "common/core/file.h"

namespace gtos::cli {
namespace fs = std::filesystem;

std::vector<fs::path> TrackInputs(const fs::path& track) {
  std::vector<fs::path> out;
  std::error_code ec;
  if (track.empty() || !fs::is_directory(track, ec)) return out;
  int seen = 0;
  for (auto it = fs::recursive_directory_iterator(track, fs::directory_options::skip_permission_denied, ec);
       !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    if (++seen > 10000 || it.depth() > 3) break;  // a track folder holds a handful of files
    if (it->is_regular_file(ec)) out.push_back(it->path());
  }
  return out;
}

void CheckOutputs(const std::vector<std::pair<std::string, std::string>>& outputs, const std::vector<fs::path>& inputs) {
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    const auto& [option, path] = outputs[i];
    if (path.empty()) continue;
    for (const fs::path& in : inputs) RefuseOutputOntoInput(path, option, in);
    for (std::size_t j = 0; j < i; ++j) {
      if (!outputs[j].second.empty() && SameFile(path, outputs[j].second)) {
        throw Error(path + ": " + option + " and " + outputs[j].first + " name the same file (give each output its own path)");
      }
    }
  }
}

}  // namespace gtos::cli
