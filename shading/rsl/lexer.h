// Tokens of preprocessed shading-language source. The preprocessor's line markers
// (`#line N "file"` and `# N "file"`) keep every token's position in the file it came from.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

#include "shading/rsl/ast.h"

namespace penumbra::rsl {

// A compile error at a source position; `what()` is "FILE:LINE:COL: error: message".
class CompileError : public std::runtime_error {
  public:
    CompileError(const SourcePos &pos, const std::string &message);
    const SourcePos &pos() const { return pos_; }
    const std::string &message() const { return message_; }
    // The message with the source line and a caret under the column, when the file is readable.
    std::string withSource() const;

  private:
    SourcePos pos_;
    std::string message_;
};

enum class Tok { End, Ident, Number, String, Punct };

struct Token {
    Tok kind = Tok::End;
    std::string text;
    double number = 0;
    SourcePos pos;
};

std::vector<Token> tokenize(const std::string &source, const std::string &file);

}  // namespace penumbra::rsl
