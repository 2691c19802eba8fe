// RIB tokens: numbers, strings, brackets and request names, each with its line.
#pragma once

#include <string>
#include <string_view>

#include "renderer/util/diagnostics.h"

namespace penumbra {

struct Token {
    enum Kind { End, Number, String, ArrayBegin, ArrayEnd, Name } kind = End;
    double number = 0;
    std::string text;  // String contents or request name
    int line = 0;
};

// Reads the whole text of a file, gunzipping it when it starts with the gzip magic.
// Throws RibError (with the includer's location) when it cannot.
std::string readRibFile(const std::string &path, const SourceLocation &from);

class Lexer {
  public:
    Lexer(std::string_view text, std::string fileName) : text_(text), file_(std::move(fileName)) {}
    Token next();
    const std::string &fileName() const { return file_; }
    SourceLocation location(int line) const { return {file_, line}; }

  private:
    [[noreturn]] void fail(const std::string &message) const;
    std::string_view text_;
    std::string file_;
    size_t pos_ = 0;
    int line_ = 1;
};

}  // namespace penumbra
