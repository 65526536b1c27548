#include "common/core/install_dirs.h"

#include <system_error>

// Set by common/core/CMakeLists.txt: the data folder relative to the programs' folder in an
// install (GNUInstallDirs: bin -> share/gtos), and the source tree's deploy/.
#ifndef GTOS_INSTALLED_DATA_FROM_BIN
#define GTOS_INSTALLED_DATA_FROM_BIN "../share/gtos"
#endif
#ifndef GTOS_SOURCE_DEPLOY_DIR
#define GTOS_SOURCE_DEPLOY_DIR "deploy"
#endif

namespace gtos {

std::filesystem::path DefaultDeployDir() {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const fs::path installed = (exe.parent_path() / GTOS_INSTALLED_DATA_FROM_BIN).lexically_normal();
    if (fs::is_directory(installed / "presets", ec)) return installed;
  }
  return fs::path(GTOS_SOURCE_DEPLOY_DIR);
}

}  // namespace gtos
