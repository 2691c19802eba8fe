// One parsed RIB request: its name, positional arguments and parameter list.
#pragma once

#include <string>
#include <vector>

#include "renderer/util/diagnostics.h"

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

}  // namespace penumbra
