#pragma once

#include <filesystem>
#include <string>

namespace gtos::testing {

std::filesystem::path GoldenDir();                 // tests/data/golden
std::filesystem::path TracksDir();                 // deploy/tracks
std::filesystem::path TrackDir(const std::string& name);
// The spiral table shared by the test processes of one build (built once, cached).
std::filesystem::path TestLutPath();
// A fresh empty directory under the system temp dir, unique per call.
std::filesystem::path MakeTempDir(const std::string& tag);

}  // namespace gtos::testing
