// Process lifetime of the helpers `gtos run` starts (gtos-coordinator, gtos-worker,
// gtos-trainer): each is given the pid of the `gtos run` that started it (--parent-pid) and ends
// when that process dies, even by SIGKILL, instead of running on as an orphan.
#pragma once

namespace gtos {

// Asks the kernel to send SIGTERM to this process when its parent dies (prctl
// PR_SET_PDEATHSIG), then checks that the parent is still `parent_pid` (it may have died before
// the request). Throws gtos::Error when it is not. Call after installing the SIGTERM handler
// that stops the program cleanly. Linux only.
void ExitWithParent(long parent_pid);

}  // namespace gtos
