// One parsed RIB request: its name, positional arguments and parameter list.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include "renderer/util/diagnostics.h"
#include "renderer/util/random.h"

namespace penumbra {

struct RibValue {
    enum Kind { Number, String, NumberArray, StringArray } kind = Number;
    std::vector<double> numbers;
    std::vector<std::string> strings;
    bool isNumeric() const { return kind == Number || kind == NumberArray; }
    bool isString() const { return kind == String || kind == StringArray; }
    size_t size() const { return isNumeric() ? numbers.size() : strings.size(); }
};

struct Request {
    std::string name;
    std::vector<RibValue> args;
    SourceLocation where;
};

// Hash chains, one per seed, that take the same words: run interleaved, two cost little more
// than one (each step waits on its own chain's multiplies only).
template <size_t N>
struct HashChains {
    std::array<uint64_t, N> h;
    void mix(uint64_t word) {
        for (uint64_t &x : h) x = mixBits(x ^ (word + 0x9e3779b97f4a7c15ULL));
    }
    void bytes(std::string_view s) {
        mix(s.size());
        for (size_t i = 0; i < s.size(); i += 8) {
            uint64_t word = 0;
            std::memcpy(&word, s.data() + i, std::min<size_t>(8, s.size() - i));
            mix(word);
        }
    }
};

inline uint64_t hashBytes(std::string_view s, uint64_t h) {
    HashChains<1> c{{h}};
    c.bytes(s);
    return c.h[0];
}

// Fingerprints of what a request says, not where it says it, one per seed: the same request in
// two frames (or two files of a sequence) hashes the same.
template <size_t N>
std::array<uint64_t, N> hashRequests(const Request &req, std::array<uint64_t, N> seeds) {
    HashChains<N> c{seeds};
    c.bytes(req.name);
    for (const RibValue &v : req.args) {
        for (uint64_t &x : c.h)
            x = mixBits(x + 0x9e3779b97f4a7c15ULL);  // hashValues(h, kind, size)
        c.mix(uint64_t(v.kind)), c.mix(v.size()), c.mix(0);
        for (double d : v.numbers) {
            uint64_t bits;
            std::memcpy(&bits, &d, sizeof bits);
            c.mix(bits);
        }
        for (const std::string &str : v.strings) c.bytes(str);
    }
    return c.h;
}

inline uint64_t hashRequest(const Request &req, uint64_t h) { return hashRequests<1>(req, {h})[0]; }

}  // namespace penumbra
