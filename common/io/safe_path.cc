#include "common/io/safe_path.h"

#include "common/core/error.h"

namespace gtos::io {

namespace {
constexpr std::size_t kMaxComponent = 255, kMaxName = 1024;
}  // namespace

std::string PrintableName(std::string_view s) {
  std::string out;
  for (const char c : s.substr(0, 200)) {
    const auto u = static_cast<unsigned char>(c);
    if (u >= 0x20 && u < 0x7f) {
      out += c;
    } else {
      static const char* kHex = "0123456789abcdef";
      out += "\\x";
      out += kHex[u >> 4];
      out += kHex[u & 15];
    }
  }
  if (s.size() > 200) out += "...";
  return out;
}

std::string WhyNotConfined(std::string_view name) {
  if (name.empty()) return "is empty";
  if (name.size() > kMaxName) return "is longer than " + std::to_string(kMaxName) + " bytes";
  if (name.front() == '/') return "is absolute";
  for (const char c : name) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u >= 0x7f) return "holds a control or non-ASCII byte";
    if (c == '\\') return "holds a backslash";
  }
  std::size_t start = 0;
  while (start <= name.size()) {
    const std::size_t end = std::min(name.find('/', start), name.size());
    const std::string_view part = name.substr(start, end - start);
    if (part.empty()) return "has an empty component";
    if (part == "." || part == "..") return "has a '" + std::string(part) + "' component";
    if (part.size() > kMaxComponent) return "has a component longer than " + std::to_string(kMaxComponent) + " bytes";
    start = end + 1;
  }
  return "";
}

std::filesystem::path ConfinedPath(const std::filesystem::path& root, std::string_view name, std::string_view what) {
  const std::string why = WhyNotConfined(name);
  if (!why.empty()) {
    throw Error(std::string(what) + ": name '" + PrintableName(name) + "' " + why +
                " (names must be relative paths inside the folder, without '..')");
  }
  return root / std::filesystem::path(std::string(name));
}

bool IsSha256Hex(std::string_view hex) {
  if (hex.size() != 64) return false;
  for (const char c : hex) {
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) return false;
  }
  return true;
}

}  // namespace gtos::io
