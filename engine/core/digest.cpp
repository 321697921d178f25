#include "engine/core/digest.h"

#include <openssl/evp.h>
#include <openssl/hmac.h>
#include <openssl/rand.h>

#include "engine/base/error.h"

namespace catra {

Sha256 sha256(std::string_view bytes) {
  Sha256 out{};
  unsigned int length = 0;
  const int ok = EVP_Digest(bytes.data(), bytes.size(), out.data(), &length, EVP_sha256(), nullptr);
  CATRA_CHECK(ok == 1 && length == out.size(), "SHA-256 failed (OpenSSL)");
  return out;
}

std::string random_bytes(std::size_t n) {
  std::string bytes(n, '\0');
  const int ok = RAND_bytes(reinterpret_cast<unsigned char*>(bytes.data()), static_cast<int>(n));
  CATRA_CHECK(ok == 1, "RAND_bytes failed (OpenSSL)");
  return bytes;
}

std::string to_hex(std::string_view bytes) {
  static constexpr char kHex[] = "0123456789abcdef";
  std::string hex;
  hex.reserve(2 * bytes.size());
  for (char c : bytes) {
    const auto b = static_cast<unsigned char>(c);
    hex += kHex[b >> 4];
    hex += kHex[b & 15];
  }
  return hex;
}

std::string to_hex(const Sha256& digest) {
  return to_hex(std::string_view(reinterpret_cast<const char*>(digest.data()), digest.size()));
}

std::string hmac_sha256_hex(std::string_view key, std::string_view message) {
  Sha256 mac{};
  unsigned int length = 0;
  const unsigned char* ok = HMAC(EVP_sha256(), key.data(), static_cast<int>(key.size()),
                                 reinterpret_cast<const unsigned char*>(message.data()), message.size(), mac.data(),
                                 &length);
  CATRA_CHECK(ok != nullptr && length == mac.size(), "HMAC-SHA-256 failed (OpenSSL)");
  return to_hex(mac);
}

std::uint64_t one_way_seed(std::uint64_t seed, std::string_view purpose) {
  std::string input(purpose);
  input += '\0';
  for (int i = 0; i < 8; ++i) input += static_cast<char>((seed >> (8 * i)) & 0xff);
  const Sha256 d = sha256(input);
  std::uint64_t out = 0;
  for (int i = 0; i < 8; ++i) out |= static_cast<std::uint64_t>(d[static_cast<std::size_t>(i)]) << (8 * i);
  return out;
}

}  // namespace catra
