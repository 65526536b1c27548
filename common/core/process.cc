#include "common/core/process.h"

#include <signal.h>
#include <sys/prctl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <string>

#include "common/core/error.h"

namespace gtos {

void ExitWithParent(long parent_pid) {
  if (parent_pid <= 1) throw Error("--parent-pid " + std::to_string(parent_pid) + ": expected the pid of the starting process");
  if (::prctl(PR_SET_PDEATHSIG, SIGTERM) != 0) {
    throw Error(std::string("--parent-pid: cannot ask to be stopped with the parent (prctl: ") + std::strerror(errno) + ")");
  }
  // The parent may have died between our start and the prctl: then we were re-parented already.
  if (static_cast<long>(::getppid()) != parent_pid) {
    throw Error("--parent-pid " + std::to_string(parent_pid) + ": that process is not (or no longer) this one's parent");
  }
}

}  // namespace gtos
