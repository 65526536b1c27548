// Where a GTOS program finds the data shipped with it: the tracks, agents, presets, DDS configs,
// DDS Security scripts and the spiral table, so that an installed package launches a cluster
// without the source tree (README "Run a cluster").
#pragma once

#include <filesystem>

namespace gtos {

// The shipped data folder (what --deploy-dir defaults to):
//   installed (cmake --install, the Debian package, the container image): the folder the install
//     rules put it in, relative to the program's own folder (/usr/bin/gtos -> /usr/share/gtos);
//   run from a build tree (build/bin/gtos): the deploy/ folder of the source tree it was built from.
// The installed folder wins when it exists, so an installed program never reads a checkout.
std::filesystem::path DefaultDeployDir();

}  // namespace gtos
