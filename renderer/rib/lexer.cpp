#include "renderer/rib/lexer.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>

namespace penumbra {

namespace {

// gzread reads gzip and plain files alike, so one stream serves both.
class GzipStream : public RibStream {
  public:
    GzipStream(gzFile file, std::string path, SourceLocation from)
        : file_(file), path_(std::move(path)), from_(std::move(from)) {}
    ~GzipStream() override { gzclose(file_); }
    size_t read(char *dst, size_t n) override {
        int got = gzread(file_, dst, unsigned(n));
        if (got < 0) {
            int code = 0;
            const char *message = gzerror(file_, &code);
            throw RibError(from_, "cannot read \"" + path_ +
                                      "\": " + (code == Z_ERRNO ? std::strerror(errno) : message));
        }
        // A gzip stream cut short reads as its end: zlib reports it only as Z_BUF_ERROR.
        if (got == 0) {
            int code = 0;
            gzerror(file_, &code);
            if (code == Z_BUF_ERROR)
                throw RibError(from_, "corrupt or truncated gzip data in \"" + path_ + "\"");
        }
        return size_t(got);
    }

  private:
    gzFile file_;
    std::string path_;
    SourceLocation from_;
};

}  // namespace

std::unique_ptr<RibStream> openRibStream(const std::string &path, const SourceLocation &from) {
    int fd;
    if (path == "-") {
        fd = dup(STDIN_FILENO);
    } else {
        struct stat st;
        if (stat(path.c_str(), &st) != 0)
            throw RibError(from, "cannot open RIB file \"" + path + "\": " + std::strerror(errno));
        if (S_ISDIR(st.st_mode))
            throw RibError(from, "\"" + path + "\" is a directory, not a RIB file");
        // Pipes stream; devices such as /dev/zero would be read forever.
        if (!S_ISREG(st.st_mode) && !S_ISFIFO(st.st_mode))
            throw RibError(from, "\"" + path + "\" is not a regular file or a pipe");
        fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    }
    if (fd < 0)
        throw RibError(from, "cannot open RIB file \"" + path + "\": " + std::strerror(errno));
    gzFile file = gzdopen(fd, "rb");
    if (!file) {
        close(fd);
        throw RibError(from, "cannot open RIB file \"" + path + "\"");
    }
    gzbuffer(file, 1 << 16);
    return std::make_unique<GzipStream>(file, path == "-" ? "<stdin>" : path, from);
}

bool Lexer::refill() {
    if (!stream_) return false;
    chunk_.resize(1 << 16);
    size_t got = stream_->read(chunk_.data(), chunk_.size());
    cur_ = chunk_.data();
    end_ = cur_ + got;
    return got > 0;
}

void Lexer::fail(const std::string &message) const { throw RibError({file_, line_}, message); }

static bool isNameStart(int c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_';
}

Token Lexer::next() {
    for (int c = peek(); c >= 0; c = peek()) {
        if (c == '\n') {
            ++line_;
            get();
        } else if (c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v') {
            get();
        } else if (c == '#') {
            while (peek() >= 0 && peek() != '\n') get();
        } else {
            break;
        }
    }
    Token tok;
    tok.line = line_;
    int c = peek();
    if (c < 0) return tok;

    if (c == '[' || c == ']') {
        get();
        tok.kind = c == '[' ? Token::ArrayBegin : Token::ArrayEnd;
        return tok;
    }
    if (c == '"') {
        get();
        tok.kind = Token::String;
        while (true) {
            int s = get();
            if (s < 0) throw RibError({file_, tok.line}, "unterminated string");
            if (s == '"') break;
            if (s == '\n') ++line_;
            if (s == '\\' && peek() >= 0) {
                int e = get();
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
                        tok.text += char(e);
                        break;
                }
                continue;
            }
            tok.text += char(s);
            // Bounds what an endless unterminated string can take.
            if (tok.text.size() > MaxStringBytes)
                throw RibError({file_, tok.line}, "string longer than 64 MiB");
        }
        return tok;
    }
    if ((c >= '0' && c <= '9') || c == '-' || c == '+' || c == '.') {
        std::string number;
        auto numberChar = [](int d) {
            return (d >= '0' && d <= '9') || d == '+' || d == '-' || d == '.' || d == 'e' ||
                   d == 'E';
        };
        while (numberChar(peek())) {
            number += char(get());
            if (number.size() > 512) fail("malformed number \"" + number.substr(0, 64) + "...\"");
        }
        // from_chars rounds as strtod does, several times faster; strtod keeps the cases it
        // reads differently (a leading '+', out of range).
        const char *first = number.data(), *last = first + number.size();
        double v = 0;
        auto [ptr, ec] = std::from_chars(first, last, v);
        if (number[0] == '+' || ec != std::errc() || ptr != last) {
            char *stop = nullptr;
            errno = 0;
            v = std::strtod(number.c_str(), &stop);
            if (stop == number.c_str() || size_t(stop - number.c_str()) != number.size())
                fail("malformed number \"" + number.substr(0, 64) + "\"");
            if (errno == ERANGE && std::abs(v) > 1.0)
                fail("number out of range \"" + number + "\"");
        }
        if (!std::isfinite(v)) fail("number is not finite \"" + number + "\"");
        // Every number becomes a float: larger ones would turn into infinities there.
        if (std::abs(v) > std::numeric_limits<float>::max())
            fail("number out of float range \"" + number + "\"");
        tok.kind = Token::Number;
        tok.number = v;
        return tok;
    }
    if (isNameStart(c)) {
        tok.kind = Token::Name;
        while (peek() >= 0 && (isNameStart(peek()) || (peek() >= '0' && peek() <= '9'))) {
            tok.text += char(get());
            if (tok.text.size() > 256)
                fail("request name too long: \"" + tok.text.substr(0, 64) + "...\"");
        }
        return tok;
    }
    if (c >= 0x80) fail("binary RIB or garbage byte in input (unsupported encoding)");
    char buf[64];
    std::snprintf(buf, sizeof buf, "unexpected character '%c' (0x%02x)", c >= 32 ? c : '?',
                  unsigned(c));
    fail(buf);
}

}  // namespace penumbra
