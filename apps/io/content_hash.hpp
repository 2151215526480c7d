#pragma once
// FNV-1a over bytes: a hash that is the same in every build and on every machine (std::hash
// need not be), for a checkpoint's checksum and a result file's content.
#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>

namespace grains {

inline constexpr std::uint64_t kFnvOffset = 1469598103934665603ull;

// `h` carries on a hash of earlier bytes (a file read in pieces).
inline std::uint64_t fnv1a(std::string_view s, std::uint64_t h = kFnvOffset) {
    for (unsigned char ch : s) {
        h ^= ch;
        h *= 1099511628211ull;
    }
    return h;
}

inline std::string hex64(std::uint64_t h) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
    return buf;
}

} // namespace grains
