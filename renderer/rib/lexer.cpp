#include "renderer/rib/lexer.h"

#include <zlib.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace penumbra {

std::string readRibFile(const std::string &path, const SourceLocation &from) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw RibError(from, "cannot open RIB file \"" + path + "\"");
    std::ostringstream buffer;
    buffer << in.rdbuf();
    std::string data = buffer.str();
    if (data.size() < 2 || uint8_t(data[0]) != 0x1f || uint8_t(data[1]) != 0x8b) return data;

    // gzip: inflate with zlib, window bits 15 + 32 for automatic header detection.
    z_stream zs{};
    if (inflateInit2(&zs, 15 + 32) != Z_OK) throw RibError(from, "zlib initialisation failed");
    zs.next_in = reinterpret_cast<Bytef *>(data.data());
    zs.avail_in = uInt(data.size());
    std::string out;
    char chunk[1 << 16];
    int status;
    do {
        zs.next_out = reinterpret_cast<Bytef *>(chunk);
        zs.avail_out = sizeof(chunk);
        status = inflate(&zs, Z_NO_FLUSH);
        if (status != Z_OK && status != Z_STREAM_END) {
            inflateEnd(&zs);
            throw RibError(from, "corrupt gzip data in \"" + path + "\"");
        }
        out.append(chunk, sizeof(chunk) - zs.avail_out);
    } while (status != Z_STREAM_END);
    inflateEnd(&zs);
    return out;
}

void Lexer::fail(const std::string &message) const { throw RibError({file_, line_}, message); }

static bool isNameStart(char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_';
}

Token Lexer::next() {
    while (pos_ < text_.size()) {
        char c = text_[pos_];
        if (c == '\n') {
            ++line_;
            ++pos_;
        } else if (c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v') {
            ++pos_;
        } else if (c == '#') {
            while (pos_ < text_.size() && text_[pos_] != '\n') ++pos_;
        } else {
            break;
        }
    }
    Token tok;
    tok.line = line_;
    if (pos_ >= text_.size()) return tok;

    char c = text_[pos_];
    if (c == '[') {
        ++pos_;
        tok.kind = Token::ArrayBegin;
        return tok;
    }
    if (c == ']') {
        ++pos_;
        tok.kind = Token::ArrayEnd;
        return tok;
    }
    if (c == '"') {
        ++pos_;
        tok.kind = Token::String;
        while (true) {
            if (pos_ >= text_.size()) throw RibError({file_, tok.line}, "unterminated string");
            char s = text_[pos_++];
            if (s == '"') break;
            if (s == '\n') ++line_;
            if (s == '\\' && pos_ < text_.size()) {
                char e = text_[pos_++];
                switch (e) {
                    case 'n':
                        tok.text += '\n';
                        break;
                    case 't':
                        tok.text += '\t';
                        break;
                    case 'r':
                        tok.text += '\r';
                        break;
                    case '\n':
                        ++line_;
                        break;  // line continuation
                    default:
                        tok.text += e;
                        break;
                }
                continue;
            }
            tok.text += s;
        }
        return tok;
    }
    if ((c >= '0' && c <= '9') || c == '-' || c == '+' || c == '.') {
        const char *begin = text_.data() + pos_;
        // Copy the candidate so strtod never reads past the view.
        size_t end = pos_;
        while (end < text_.size() &&
               std::string_view("0123456789+-.eE").find(text_[end]) != std::string_view::npos)
            ++end;
        std::string number(begin, end - pos_);
        char *stop = nullptr;
        errno = 0;
        double v = std::strtod(number.c_str(), &stop);
        if (stop == number.c_str() || size_t(stop - number.c_str()) != number.size())
            fail("malformed number \"" + number + "\"");
        if (errno == ERANGE && std::abs(v) > 1.0) fail("number out of range \"" + number + "\"");
        if (!std::isfinite(v)) fail("number is not finite \"" + number + "\"");
        pos_ = end;
        tok.kind = Token::Number;
        tok.number = v;
        return tok;
    }
    if (isNameStart(c)) {
        size_t begin = pos_;
        while (pos_ < text_.size() &&
               (isNameStart(text_[pos_]) || (text_[pos_] >= '0' && text_[pos_] <= '9')))
            ++pos_;
        tok.kind = Token::Name;
        tok.text = std::string(text_.substr(begin, pos_ - begin));
        return tok;
    }
    if (uint8_t(c) >= 0x80) fail("binary RIB or garbage byte in input (unsupported encoding)");
    char buf[64];
    std::snprintf(buf, sizeof buf, "unexpected character '%c' (0x%02x)", c >= 32 ? c : '?',
                  unsigned(uint8_t(c)));
    fail(buf);
}

}  // namespace penumbra
