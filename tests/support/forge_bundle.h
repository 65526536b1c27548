// Test support: racer bundles as a forger who knows the format writes them (issue 25): the header
// edited, the lengths and the checksum made right again, so that only the loader's own checks of
// each field stand between the bundle and a race (tests/objective, tests/dds/hostile_peer.cc).
#pragma once

#include <functional>
#include <string>

namespace gtos::testing {

// The racer bundle `bytes` with its header text replaced by edit(header).
std::string RewriteBundleHeader(const std::string& bytes, const std::function<std::string(const std::string&)>& edit);

// The header (compact JSON) with its first "key":VALUE replaced by "key":value; key "+dup" puts
// a second "decisions":value before the others.
std::string SetHeaderField(const std::string& header, const std::string& key, const std::string& value);

}  // namespace gtos::testing
