#include "common/core/error.h"

namespace gtos {

void ThrowCheckFailure(const char* expr, const char* file, int line, const std::string& detail) {
  throw InternalError(std::string("internal check failed: ") + expr + " at " + file + ":" +
                      std::to_string(line) + (detail.empty() ? "" : " (" + detail + ")"));
}

}  // namespace gtos
