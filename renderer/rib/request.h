// One parsed RIB request: its name, positional arguments and parameter list.
#pragma once

#include <algorithm>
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

inline uint64_t hashBytes(std::string_view s, uint64_t h) {
    h = mixBits(h ^ (s.size() + 0x9e3779b97f4a7c15ULL));
    for (size_t i = 0; i < s.size(); i += 8) {
        uint64_t word = 0;
        std::memcpy(&word, s.data() + i, std::min<size_t>(8, s.size() - i));
        h = mixBits(h ^ (word + 0x9e3779b97f4a7c15ULL));
    }
    return h;
}

// A fingerprint of what a request says, not where it says it: the same request in two frames
// (or two files of a sequence) hashes the same.
inline uint64_t hashRequest(const Request &req, uint64_t h) {
    h = hashBytes(req.name, h);
    for (const RibValue &v : req.args) {
        h = hashValues(h, uint64_t(v.kind), v.size());
        for (double d : v.numbers) {
            uint64_t bits;
            std::memcpy(&bits, &d, sizeof bits);
            h = mixBits(h ^ (bits + 0x9e3779b97f4a7c15ULL));
        }
        for (const std::string &str : v.strings) h = hashBytes(str, h);
    }
    return h;
}

}  // namespace penumbra
