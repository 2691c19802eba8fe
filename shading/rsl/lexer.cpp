#include "shading/rsl/lexer.h"

#include <cctype>
#include <cstdlib>
#include <fstream>

namespace penumbra::rsl {

CompileError::CompileError(const SourcePos &pos, const std::string &message)
    : std::runtime_error(pos.file + ":" + std::to_string(pos.line) + ":" +
                         std::to_string(pos.column) + ": error: " + message),
      pos_(pos),
      message_(message) {}

std::string CompileError::withSource() const {
    std::string out = what();
    std::ifstream in(pos_.file);
    std::string line;
    for (int i = 0; i < pos_.line && std::getline(in, line); ++i) {
    }
    if (!in || pos_.line <= 0) return out;
    out += "\n  " + line + "\n  ";
    for (int i = 1; i < pos_.column && i <= int(line.size()); ++i)
        out += line[i - 1] == '\t' ? '\t' : ' ';
    return out + "^";
}

namespace {

// The two-character operators (one-character ones are any of the punctuation below).
const char *const kPunct[] = {"+=", "-=", "*=", "/=", "==", "!=", "<=", ">=", "&&", "||"};

// A preprocessor line marker: "# 12 \"file\"" or "#line 12 \"file\""; false for other lines.
bool lineMarker(const std::string &s, size_t at, size_t end, int *line, std::string *file) {
    size_t i = at + 1;
    while (i < end && (s[i] == ' ' || s[i] == '\t')) ++i;
    if (s.compare(i, 4, "line") == 0) i += 4;
    while (i < end && (s[i] == ' ' || s[i] == '\t')) ++i;
    if (i >= end || !std::isdigit(static_cast<unsigned char>(s[i]))) return false;
    *line = std::atoi(s.c_str() + i);
    size_t q = s.find('"', i);
    if (q != std::string::npos && q < end) {
        size_t q2 = s.find('"', q + 1);
        if (q2 != std::string::npos && q2 < end) *file = s.substr(q + 1, q2 - q - 1);
    }
    return true;
}

}  // namespace

std::vector<Token> tokenize(const std::string &s, const std::string &fileName) {
    std::vector<Token> out;
    std::string file = fileName;
    int line = 1;
    size_t lineStart = 0, i = 0, n = s.size();
    bool atLineStart = true;
    auto here = [&](size_t at) { return SourcePos{file, line, int(at - lineStart) + 1}; };
    while (i < n) {
        char c = s[i];
        if (c == '\n') {
            ++line, ++i, lineStart = i, atLineStart = true;
            continue;
        }
        if (c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v') {
            ++i;
            continue;
        }
        if (c == '#' && atLineStart) {
            size_t end = s.find('\n', i);
            if (end == std::string::npos) end = n;
            int markLine;
            std::string markFile = file;
            if (lineMarker(s, i, end, &markLine, &markFile)) {
                file = markFile;
                line = markLine - 1;  // the newline ending the marker counts it
            }                         // other directives (#pragma) are skipped
            i = end;
            continue;
        }
        atLineStart = false;
        if (c == '/' && i + 1 < n && s[i + 1] == '/') {
            while (i < n && s[i] != '\n') ++i;
            continue;
        }
        if (c == '/' && i + 1 < n && s[i + 1] == '*') {
            SourcePos start = here(i);
            i += 2;
            while (i + 1 < n && !(s[i] == '*' && s[i + 1] == '/')) {
                if (s[i] == '\n') ++line, lineStart = i + 1;
                ++i;
            }
            if (i + 1 >= n) throw CompileError(start, "unterminated comment");
            i += 2;
            continue;
        }
        Token t;
        t.pos = here(i);
        if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
            size_t j = i;
            while (j < n && (std::isalnum(static_cast<unsigned char>(s[j])) || s[j] == '_')) ++j;
            t.kind = Tok::Ident;
            t.text = s.substr(i, j - i);
            i = j;
        } else if (std::isdigit(static_cast<unsigned char>(c)) ||
                   (c == '.' && i + 1 < n && std::isdigit(static_cast<unsigned char>(s[i + 1])))) {
            char *end = nullptr;
            t.kind = Tok::Number;
            t.number = std::strtod(s.c_str() + i, &end);
            size_t j = size_t(end - s.c_str());
            if (j < n && (s[j] == 'f' || s[j] == 'F')) ++j;  // C-style float suffix
            t.text = s.substr(i, j - i);
            i = j;
        } else if (c == '"') {
            t.kind = Tok::String;
            size_t j = i + 1;
            while (j < n && s[j] != '"') {
                if (s[j] == '\n') throw CompileError(t.pos, "unterminated string");
                if (s[j] == '\\' && j + 1 < n) {
                    char e = s[j + 1];
                    t.text += e == 'n' ? '\n' : e == 't' ? '\t' : e;
                    j += 2;
                } else {
                    t.text += s[j++];
                }
            }
            if (j >= n) throw CompileError(t.pos, "unterminated string");
            i = j + 1;
        } else {
            t.kind = Tok::Punct;
            t.text = std::string(1, c);
            for (const char *p : kPunct)
                if (s.compare(i, 2, p) == 0) t.text = p;
            if (t.text.size() == 1 &&
                std::string("+-*/^.=<>!?:;,(){}[]&|").find(c) == std::string::npos)
                throw CompileError(t.pos, std::string("unexpected character '") + c + "'");
            i += t.text.size();
        }
        out.push_back(std::move(t));
    }
    Token end;
    end.pos = here(i);
    out.push_back(end);
    return out;
}

}  // namespace penumbra::rsl
