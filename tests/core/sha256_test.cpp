// core::sha256_hex against FIPS 180-4's examples, and build_info's shape.
#include "trackgrasp/core/sha256.hpp"

#include <gtest/gtest.h>

#include <string>

#include "trackgrasp/core/build_info.hpp"

namespace trackgrasp::core {
namespace {

TEST(Sha256, KnownDigests) {
  EXPECT_EQ(sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
            "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
  EXPECT_EQ(sha256_hex(std::string(1000000, 'a')),
            "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
  EXPECT_NE(sha256_hex("abc "), sha256_hex("abc"));
}

TEST(BuildInfo, VersionAndCommitAreRecorded) {
  EXPECT_EQ(version(), "0.1.0");
  const std::string c(git_commit());
  // 40 hex digits (+ "-dirty"), or "unknown" outside a git checkout.
  if (c != "unknown") {
    ASSERT_GE(c.size(), 40u);
    EXPECT_EQ(c.find_first_not_of("0123456789abcdef"), 40u == c.size() ? std::string::npos : 40u);
    if (c.size() > 40) {
      EXPECT_EQ(c.substr(40), "-dirty");
    }
  }
}

}  // namespace
}  // namespace trackgrasp::core
