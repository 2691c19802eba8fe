#include "renderer/rib/lexer.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>
#include <zlib.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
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
static bool isNameChar(int c) { return isNameStart(c) || (c >= '0' && c <= '9'); }
static bool isNumberChar(int c) {
    return (c >= '0' && c <= '9') || c == '+' || c == '-' || c == '.' || c == 'e' || c == 'E';
}

// The common short decimal at p, such as "-0.0312", exactly as from_chars reads it: at most 15
// digits and a power of ten up to 22 are both exact doubles, so one correctly rounded multiply
// or divide is the correctly rounded value (Clinger's fast path). Returns where it ends, or
// null for anything else (left to from_chars and strtod).
static const char *fastDecimal(const char *p, const char *end, double &value) {
    static constexpr double powers[] = {1e0,  1e1,  1e2,  1e3,  1e4,  1e5,  1e6,  1e7,
                                        1e8,  1e9,  1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
                                        1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};
    bool negative = p < end && *p == '-';
    p += negative;
    uint64_t mantissa = 0;
    int digits = 0, exponent = 0;
    for (; p < end && *p >= '0' && *p <= '9'; ++p, ++digits)
        mantissa = mantissa * 10 + uint64_t(*p - '0');
    if (p < end && *p == '.')
        for (++p; p < end && *p >= '0' && *p <= '9'; ++p, ++digits, --exponent)
            mantissa = mantissa * 10 + uint64_t(*p - '0');
    if (digits == 0 || digits > 15) return nullptr;
    if (p < end && (*p == 'e' || *p == 'E')) {
        ++p;
        bool minus = p < end && *p == '-';
        p += p < end && (*p == '-' || *p == '+');
        if (!(p < end && *p >= '0' && *p <= '9')) return nullptr;
        int e = 0;
        for (; p < end && *p >= '0' && *p <= '9' && e < 1000; ++p) e = e * 10 + (*p - '0');
        exponent += minus ? -e : e;
    }
    if (exponent < -22 || exponent > 22) return nullptr;
    double v = double(mantissa);  // exact: below 10^15
    v = exponent < 0 ? v / powers[-exponent] : v * powers[exponent];
    value = negative ? -v : v;
    return p;
}

double Lexer::numberValue(std::string_view number) const {
    double v = 0;
    const char *end = number.data() + number.size();
    if (fastDecimal(number.data(), end, v) == end) return v;  // finite, within float range
    // from_chars rounds as strtod does, several times faster; strtod keeps the cases it
    // reads differently (a leading '+', out of range).
    const char *first = number.data(), *last = first + number.size();
    auto [ptr, ec] = std::from_chars(first, last, v);
    if (number[0] == '+' || ec != std::errc() || ptr != last) {
        std::string text(number);  // strtod wants a terminated string
        char *stop = nullptr;
        errno = 0;
        v = std::strtod(text.c_str(), &stop);
        if (stop == text.c_str() || size_t(stop - text.c_str()) != text.size())
            fail("malformed number \"" + text.substr(0, 64) + "\"");
        if (errno == ERANGE && std::abs(v) > 1.0) fail("number out of range \"" + text + "\"");
    }
    if (!std::isfinite(v)) fail("number is not finite \"" + std::string(number) + "\"");
    // Every number becomes a float: larger ones would turn into infinities there.
    if (std::abs(v) > std::numeric_limits<float>::max())
        fail("number out of float range \"" + std::string(number) + "\"");
    return v;
}

void Lexer::appendNumbers(std::vector<double> &out) {
    const char *p = cur_;
    while (true) {
        for (; p < end_ && (*p == ' ' || *p == '\n' || *p == '\t' || *p == '\r'); ++p)
            line_ += *p == '\n';
        if (p == end_) break;
        // The decimals next() reads in one pass, under the same condition; others are its.
        double v;
        const char *stop = fastDecimal(p, end_, v);
        if (!stop || stop == end_ || isNumberChar((unsigned char)*stop)) break;
        out.push_back(v);
        p = stop;
    }
    cur_ = p;
}

Token Lexer::next() {
    // Blanks and comments, within the chunk but for a refill at its end.
    while (cur_ < end_ || refill()) {
        const char c = *cur_;
        if (c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v') {
            ++cur_;
        } else if (c == '\n') {
            ++line_;
            ++cur_;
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
        tok.kind = Token::Number;
        // A number wholly inside the chunk is read where it lies; one across a refill is copied.
        // The short decimal in one pass, when nothing of the number follows where it ends.
        if (const char *stop = fastDecimal(cur_, end_, tok.number);
            stop && stop < end_ && !isNumberChar((unsigned char)*stop)) {
            cur_ = stop;
            return tok;
        }
        const char *last = cur_;
        while (last < end_ && isNumberChar((unsigned char)*last)) ++last;
        if (last < end_ && last - cur_ <= MaxNumberBytes) {
            tok.number = numberValue(std::string_view(cur_, size_t(last - cur_)));
            cur_ = last;
            return tok;
        }
        std::string number;
        while (isNumberChar(peek())) {
            number += char(get());
            if (number.size() > MaxNumberBytes)
                fail("malformed number \"" + number.substr(0, 64) + "...\"");
        }
        tok.number = numberValue(number);
        return tok;
    }
    if (isNameStart(c)) {
        tok.kind = Token::Name;
        const char *last = cur_;
        while (last < end_ && isNameChar((unsigned char)*last)) ++last;
        if (last < end_ && last - cur_ <= 256) {
            tok.text.assign(cur_, last);
            cur_ = last;
            return tok;
        }
        while (isNameChar(peek())) {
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
