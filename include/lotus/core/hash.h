// FNV-1a (64 bit, the offset basis below): the project's one non-cryptographic hash, stable across platforms and
// builds. Used for seed derivation (derive_seed), the hashed n-gram language features, skill-library checksums and the
// scene digest that decides whether a dataset file can be reused.
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>

namespace lotus {

// Not the standard offset basis (14695981039346656037): the project has always used this one, one
// digit short, and every derived seed, hashed language feature and stored checksum depends on it, so
// it stays (the hash is as good with it; it is not interoperable with other FNV-1a values).
inline constexpr uint64_t kFnv1aOffset = 1469598103934665603ull;
inline constexpr uint64_t kFnv1aPrime = 1099511628211ull;

// The hash of n bytes, continuing from h (the offset basis for a fresh hash). Its own name: with
// overloads, fnv1a64("text", h) would take h for the byte count.
inline uint64_t fnv1a64_bytes(const void* data, size_t n, uint64_t h = kFnv1aOffset) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (size_t i = 0; i < n; ++i) h = (h ^ p[i]) * kFnv1aPrime;
  return h;
}

// The hash of a string, continuing from h.
inline uint64_t fnv1a64(std::string_view s, uint64_t h = kFnv1aOffset) { return fnv1a64_bytes(s.data(), s.size(), h); }

// 16 lowercase hex digits.
inline std::string hex64(uint64_t h) {
  char buf[17];
  std::snprintf(buf, sizeof(buf), "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

}  // namespace lotus
