#include "common/core/error.h"

namespace gtos {

std::string OneLine(std::string_view what) {
  std::string out;
  out.reserve(what.size());
  for (const char ch : what) {
    const unsigned char c = static_cast<unsigned char>(ch);
    if (ch == '\n') {
      out += "\\n";
    } else if (ch == '\r') {
      out += "\\r";
    } else if (c < 0x20 || c == 0x7F) {
      static const char* kHex = "0123456789ABCDEF";
      out += "\\x";
      out += kHex[c >> 4];
      out += kHex[c & 15];
    } else {
      out += ch;
    }
  }
  return out;
}


void ThrowCheckFailure(const char* expr, const char* file, int line, const std::string& detail) {
  throw InternalError(std::string("internal check failed: ") + expr + " at " + file + ":" +
                      std::to_string(line) + (detail.empty() ? "" : " (" + detail + ")"));
}

}  // namespace gtos
