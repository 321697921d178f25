// One-way digests (OpenSSL's libcrypto): a seed that cannot be traced back
// to the seed it came from, and a subject identifier that cannot be traced
// back to the person (issue 12).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>

namespace catra {

using Sha256 = std::array<std::uint8_t, 32>;

Sha256 sha256(std::string_view bytes);
// `n` bytes from OpenSSL's cryptographically secure generator (RAND_bytes).
std::string random_bytes(std::size_t n);
// Bytes as lower-case hex digits, two per byte.
std::string to_hex(std::string_view bytes);
std::string to_hex(const Sha256& digest);
// HMAC-SHA-256 (RFC 2104) of `message` under `key`, as 64 lower-case hex digits.
std::string hmac_sha256_hex(std::string_view key, std::string_view message);

// A seed derived one way from `seed` for `purpose`: the first 8 bytes (little
// endian) of SHA-256(purpose, a zero byte, `seed` as 8 little-endian bytes).
// Whoever holds the result cannot recover `seed` (SHA-256 preimage
// resistance), so a strategy given its own seed cannot rebuild the simulated
// observer's draws, which come from `seed` itself.
std::uint64_t one_way_seed(std::uint64_t seed, std::string_view purpose);

}  // namespace catra
