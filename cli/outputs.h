// Outputs of the `gtos` commands are never written onto an input, nor two outputs onto one file
// (issue 18): every command lists its inputs (the track folder's files, agent, vehicle and policy
// files, a run directory's config, population and model) and its output paths, and refuses a
// clash with one line before it computes anything.
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace gtos::cli {

// Every regular file under a track folder (the map image may sit in a subfolder); empty when
// `track` is not a folder (loading it then reports why).
std::vector<std::filesystem::path> TrackInputs(const std::filesystem::path& track);

// outputs: (option, path) pairs, empty paths skipped. Throws gtos::Error("<path>: <option> would
// overwrite the input <input> ...") or ("<path>: <option> and <other> name the same file ...").
void CheckOutputs(const std::vector<std::pair<std::string, std::string>>& outputs,
                  const std::vector<std::filesystem::path>& inputs);

}  // namespace gtos::cli
