#include "tests/support/forge_bundle.h"

#include <string_view>

#include "common/core/error.h"
#include "common/io/bytes.h"
#include "common/io/sha256.h"

namespace gtos::testing {

std::string RewriteBundleHeader(const std::string& bytes, const std::function<std::string(const std::string&)>& edit) {
  if (bytes.size() < 8 + 4 + 8 + 8 + 64) throw Error("forge: too short for a racer bundle");
  io::ByteReader r(std::string_view(bytes).substr(8, bytes.size() - 8 - 64), "forge");
  const auto version = r.Get<std::uint32_t>();
  const std::string header = r.GetString();
  const std::string model = r.GetString();
  io::ByteWriter w;
  for (const char c : bytes.substr(0, 8)) w.Put<char>(c);
  w.Put<std::uint32_t>(version);
  w.PutString(edit(header));
  w.PutString(model);
  std::string out = w.Take();
  return out + io::Sha256Hex(out);
}

std::string SetHeaderField(const std::string& header, const std::string& key, const std::string& value) {
  if (key == "+dup") return "{\"decisions\":" + value + "," + header.substr(1);
  const std::string k = "\"" + key + "\":";
  const std::size_t at = header.find(k);
  if (at == std::string::npos) throw Error("forge: the header has no field " + key);
  std::size_t end = at + k.size();
  int depth = 0;
  bool in_string = false;
  for (; end < header.size(); ++end) {
    const char c = header[end];
    if (in_string) {
      if (c == '\\') ++end;
      else if (c == '"') in_string = false;
      continue;
    }
    if (c == '"') in_string = true;
    else if (c == '[' || c == '{') ++depth;
    else if (c == ']' || c == '}') {
      if (depth == 0) break;
      --depth;
    } else if (c == ',' && depth == 0) break;
  }
  return header.substr(0, at + k.size()) + value + header.substr(end);
}

}  // namespace gtos::testing
