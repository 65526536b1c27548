// The check every Register*Tasks ends with (register.h): the kinds this program registered for
// a role against the kinds the stages declare for it.
#pragma once

#include <string>

#include "common/config/stage.h"
#include "common/core/error.h"
#include "common/jobs/runtime.h"

namespace gtos::tasks {

// Throws gtos::Error naming the first declared kind of `role` that is not registered (or is
// registered for another role): its kinds library is not linked into this program.
inline void CheckRoleKinds(const std::string& role) {
  for (const config::Stage& s : config::Stages()) {
    for (const config::StageKind& k : s.kinds) {
      if (k.role != role) continue;
      if (!jobs::IsKnownTaskKind(k.kind) || jobs::RoleOf(k.kind) != role) {
        throw Error("the " + s.name + " stage declares task kind '" + k.kind + "' for role " + role +
                    ", but this program registered no such " + role +
                    " kind (its gtos_stage() line in common/CMakeLists.txt must list the kind's source after " + role +
                    ")");
      }
    }
  }
}

}  // namespace gtos::tasks
