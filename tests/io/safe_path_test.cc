#include "common/io/safe_path.h"

#include <gtest/gtest.h>

#include <string>

#include "common/core/error.h"

namespace gtos::io {
namespace {

TEST(SafePathTest, AcceptsRelativeNamesInsideTheFolder) {
  for (const char* ok : {"population.csv", "track/Spielberg/Spielberg_map.png", "dataset/regret_features.npy",
                         "a.b/c-d_e", "..hidden", "x..y", "model/regret_mlp.json"}) {
    EXPECT_EQ(WhyNotConfined(ok), "") << ok;
    EXPECT_EQ(ConfinedPath("/root/job", ok, "t").string(), std::string("/root/job/") + ok);
  }
}

TEST(SafePathTest, RefusesEveryWayOut) {
  const std::string nul("a\0b", 3);
  for (const std::string& bad : {std::string(""), std::string("/etc/passwd"), std::string("../x"),
                                 std::string("../../../tmp/x"), std::string("a/../../x"), std::string("a/.."),
                                 std::string("./a"), std::string("a/./b"), std::string("a//b"), std::string("a/"),
                                 std::string("a\\..\\b"), nul, std::string("a\nb"), std::string("caf\xc3\xa9"),
                                 std::string(1025, 'a'), std::string(256, 'b')}) {
    EXPECT_NE(WhyNotConfined(bad), "") << PrintableName(bad);
    EXPECT_THROW((void)ConfinedPath("/root/job", bad, "t"), Error) << PrintableName(bad);
  }
  // 255-byte components are fine; the message names the source and prints control bytes escaped.
  EXPECT_EQ(WhyNotConfined(std::string(255, 'c')), "");
  try {
    (void)ConfinedPath("/j", "../\x01x", "job r/synthesize/0");
    FAIL();
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind("job r/synthesize/0: name '../\\x01x' ", 0), 0u) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos);
  }
}

TEST(SafePathTest, Sha256HexIsExactlySixtyFourLowercaseHexDigits) {
  const std::string h = "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855";
  EXPECT_TRUE(IsSha256Hex(h));
  EXPECT_FALSE(IsSha256Hex(h.substr(1)));
  EXPECT_FALSE(IsSha256Hex(h + "0"));
  std::string upper = h;
  upper[0] = 'E';
  EXPECT_FALSE(IsSha256Hex(upper));
  EXPECT_FALSE(IsSha256Hex("../" + h.substr(3)));
}

}  // namespace
}  // namespace gtos::io
