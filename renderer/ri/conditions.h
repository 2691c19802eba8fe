// RIB conditionals (IfBegin "expr" / ElseIf "expr"): a small expression language over the
// frame number and user options and attributes, as PRMan and 3Delight read it:
//   $Frame == 2 && $user:pass == 'beauty'      !($user:shadows)      $user:name =~ 'hero.*'
#pragma once

#include <functional>
#include <optional>
#include <string>

namespace penumbra {

// A variable's value: a number, or a string when `isString`.
struct ConditionValue {
    bool isString = false;
    double number = 0;
    std::string text;
};

// The value of "$name" (name without the $, e.g. "Frame" or "user:pass"); nullopt when it is not
// defined (an undefined variable is the empty string).
using ConditionLookup = std::function<std::optional<ConditionValue>(const std::string &name)>;

// Evaluates `expression`; throws std::invalid_argument naming the problem when it is malformed.
bool evaluateCondition(const std::string &expression, const ConditionLookup &lookup);

}  // namespace penumbra
