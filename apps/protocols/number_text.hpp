#pragma once
// A double as a message shows it: six significant digits, exponent form when large or small
// (std::to_string prints %f: 300 digits for 1e300, and 0.000000 for 1e-30).
#include <charconv>
#include <cmath>
#include <cstdio>
#include <string>

namespace grains {

inline std::string number_text(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.6g", v);
    return b;
}

// Twelve significant digits, for the scene loader's geometry messages (a lattice side or a
// range that must be compared with another to its last printed digit).
inline std::string number_text12(double v) {
    char b[40];
    std::snprintf(b, sizeof b, "%.12g", v);
    return b;
}

// A whole number of periods or steps as a message shows it ("23714087"), or number_text where
// a double no longer counts whole numbers (beyond 1e15 no run is that long anyway).
inline std::string whole_text(double v) {
    if (!(v < 1e15))
        return number_text(v);
    char b[32];
    std::snprintf(b, sizeof b, "%.0f", v);
    return b;
}

// The shortest text that reads back as the same double (1e-07, not 9.9999999999999995e-08):
// a value grains writes into a --set of its own, which messages then show as typed.
inline std::string exact_text(double v) {
    char b[40];
    const auto r = std::to_chars(b, b + sizeof b, v);
    return std::string(b, r.ptr);
}

// exact_text, with a whole number below 2^53 written whole (100000, not 1e+05): a file's cell
// or a key's value that counts something reads as the count, and as an integer it was.
inline std::string exact_number_text(double v) {
    if (std::abs(v) < 9007199254740992.0 && v == std::trunc(v)) {
        char b[40];
        const auto r = std::to_chars(b, b + sizeof b, v, std::chars_format::fixed);
        return std::string(b, r.ptr);
    }
    return exact_text(v);
}

} // namespace grains
