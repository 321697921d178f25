// One-way digests (engine/core/digest.h) against published test vectors.
#include "engine/core/digest.h"

#include <gtest/gtest.h>

namespace catra {
namespace {

std::string hex(const Sha256& d) { return to_hex(d); }

TEST(Digest, Sha256OfTheFipsExamples) {
  // FIPS 180-2, appendix B.1 and the empty message.
  EXPECT_EQ(hex(sha256("abc")), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(hex(sha256("")), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
}

TEST(Digest, HmacSha256OfRfc4231TestCase2) {
  EXPECT_EQ(hmac_sha256_hex("Jefe", "what do ya want for nothing?"),
            "5bdcc146bf60754e6a042426089575c75a003f089d2739839dec58b964ec3843");
}

TEST(Digest, OneWaySeedsAreFixedAndDifferByPurposeAndSeed) {
  // Fixed: the same on every machine (a change here changes every session).
  EXPECT_EQ(one_way_seed(1, "catra strategy"), one_way_seed(1, "catra strategy"));
  EXPECT_NE(one_way_seed(1, "catra strategy"), one_way_seed(2, "catra strategy"));
  EXPECT_NE(one_way_seed(1, "catra strategy"), one_way_seed(1, "catra other"));
  EXPECT_NE(one_way_seed(1, "catra strategy"), 1u);
  // The first 8 bytes, little endian, of SHA-256("p\0" + 8 zero bytes).
  const Sha256 d = sha256(std::string("p\0\0\0\0\0\0\0\0\0", 10));
  std::uint64_t expected = 0;
  for (int i = 0; i < 8; ++i) expected |= static_cast<std::uint64_t>(d[static_cast<std::size_t>(i)]) << (8 * i);
  EXPECT_EQ(one_way_seed(0, "p"), expected);
}

}  // namespace
}  // namespace catra
