// RIB tokens: numbers, strings, brackets and request names, each with its line.
#pragma once

#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "renderer/util/diagnostics.h"

namespace penumbra {

struct Token {
    enum Kind { End, Number, String, ArrayBegin, ArrayEnd, Name } kind = End;
    double number = 0;
    std::string text;  // String contents or request name
    int line = 0;
};

// A RIB byte stream, read in chunks: files, pipes and stdin are never held whole.
class RibStream {
  public:
    virtual ~RibStream() = default;
    // Up to n bytes into dst; 0 at the end. Throws RibError when the stream is corrupt.
    virtual size_t read(char *dst, size_t n) = 0;
};

// Opens a RIB file (plain or gzip) as a stream; "-" is standard input. A directory, a device
// or a missing file is a RibError at `from`.
std::unique_ptr<RibStream> openRibStream(const std::string &path, const SourceLocation &from);

class Lexer {
  public:
    // Over text the caller keeps alive.
    Lexer(std::string_view text, std::string fileName) : file_(std::move(fileName)) {
        cur_ = text.data();
        end_ = text.data() + text.size();
    }
    Lexer(std::unique_ptr<RibStream> stream, std::string fileName)
        : stream_(std::move(stream)), file_(std::move(fileName)) {}
    Token next();
    // Numbers standing one after another from here, appended to `out` with exactly next()'s
    // values and lines; stops before anything else (a bracket, a name, a comment, a number it
    // leaves to next(), the end of the chunk). Long number arrays skip a token each.
    void appendNumbers(std::vector<double> &out);
    static constexpr size_t MaxStringBytes = 64u << 20;
    const std::string &fileName() const { return file_; }
    SourceLocation location(int line) const { return {file_, line}; }

  private:
    [[noreturn]] void fail(const std::string &message) const;
    static constexpr long MaxNumberBytes = 512;
    // A number's text as a double, or a RibError: malformed, out of float range, not finite.
    double numberValue(std::string_view number) const;
    // The next byte (-1 at the end), refilling the chunk from the stream when it runs out.
    int peek() { return cur_ < end_ || refill() ? (unsigned char)*cur_ : -1; }
    int get() { return cur_ < end_ || refill() ? (unsigned char)*cur_++ : -1; }
    bool refill();

    std::unique_ptr<RibStream> stream_;
    std::string chunk_;
    const char *cur_ = nullptr, *end_ = nullptr;
    std::string file_;
    int line_ = 1;
};

}  // namespace penumbra
