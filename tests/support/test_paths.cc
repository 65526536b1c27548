#include "tests/support/test_paths.h"

#include <atomic>
#include <unistd.h>

namespace gtos::testing {

std::filesystem::path GoldenDir() { return std::filesystem::path(GTOS_TEST_DATA_DIR) / "golden"; }
std::filesystem::path TracksDir() { return std::filesystem::path(GTOS_DEPLOY_DIR) / "tracks"; }
std::filesystem::path TrackDir(const std::string& name) { return TracksDir() / name; }

std::filesystem::path TestLutPath() { return std::filesystem::path(GTOS_TEST_CACHE_DIR) / "spiral_lut.bin"; }

std::filesystem::path MakeTempDir(const std::string& tag) {
  static std::atomic<int> counter{0};
  auto dir = std::filesystem::temp_directory_path() /
             ("gtos-test-" + tag + "-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

}  // namespace gtos::testing
