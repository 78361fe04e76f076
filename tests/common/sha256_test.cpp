// SHA-256 against the digests FIPS 180-4's examples and the NIST test vectors give.
#include "ballplate/common/sha256.hpp"

#include <gtest/gtest.h>

namespace ballplate::common {
namespace {

TEST(Sha256, MatchesTheStandardsTestVectors) {
    EXPECT_EQ(sha256Hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
    EXPECT_EQ(sha256Hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
    // 56 bytes: the length no longer fits in the first block's padding.
    EXPECT_EQ(sha256Hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq"),
              "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
    EXPECT_EQ(sha256Hex(std::string(1000000, 'a')),
              "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}

TEST(Sha256, OneChangedByteChangesTheDigest) {
    EXPECT_NE(sha256Hex("{\"tilt_limit_deg\": 20}"), sha256Hex("{\"tilt_limit_deg\": 21}"));
}

}  // namespace
}  // namespace ballplate::common
