#include "renderer/ri/conditions.h"

#include <regex.h>
#include <cctype>
#include <cstdlib>
#include <stdexcept>

#include "renderer/util/diagnostics.h"

namespace penumbra {

namespace {

// Recursive descent over: or := and {'||' and}; and := not {'&&' not}; not := '!' not | cmp;
// cmp := primary [op primary]; primary := '(' or ')' | number | 'text' | "text" | $name.
class ConditionParser {
  public:
    ConditionParser(const std::string &text, const ConditionLookup &lookup)
        : s_(text), lookup_(lookup) {}

    bool parse() {
        ConditionValue v = orExpr();
        skipSpace();
        if (i_ != s_.size()) fail("unexpected \"" + s_.substr(i_) + "\"");
        return truth(v);
    }

  private:
    [[noreturn]] void fail(const std::string &what) const {
        throw std::invalid_argument("condition \"" + s_ + "\": " + what);
    }
    void skipSpace() {
        while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_]))) ++i_;
    }
    bool accept(const char *token) {
        skipSpace();
        size_t n = std::char_traits<char>::length(token);
        if (s_.compare(i_, n, token) != 0) return false;
        i_ += n;
        return true;
    }
    static bool truth(const ConditionValue &v) {
        return v.isString ? !v.text.empty() : v.number != 0;
    }
    static ConditionValue boolean(bool b) { return {false, b ? 1.0 : 0.0, ""}; }
    static std::string asText(const ConditionValue &v) {
        return v.isString ? v.text : formatNumber(v.number);
    }

    ConditionValue orExpr() {
        ConditionValue v = andExpr();
        while (accept("||")) {
            ConditionValue w = andExpr();
            v = boolean(truth(v) || truth(w));
        }
        return v;
    }
    ConditionValue andExpr() {
        ConditionValue v = notExpr();
        while (accept("&&")) {
            ConditionValue w = notExpr();
            v = boolean(truth(v) && truth(w));
        }
        return v;
    }
    ConditionValue notExpr() {
        skipSpace();
        if (i_ + 1 < s_.size() && s_[i_] == '!' && s_[i_ + 1] != '=') {
            ++i_;
            if (++depth_ > 100) fail("nested too deeply");
            ConditionValue v = boolean(!truth(notExpr()));
            --depth_;
            return v;
        }
        return comparison();
    }
    ConditionValue comparison() {
        ConditionValue a = primary();
        for (const char *op : {"==", "!=", "<=", ">=", "=~", "<", ">"}) {
            if (!accept(op)) continue;
            ConditionValue b = primary();
            std::string o = op;
            if (o == "=~") {
                // POSIX extended regular expressions, as a shell user writes them.
                if (asText(a).size() > 1024 || asText(b).size() > 256)
                    fail("=~ takes a pattern of at most 256 and a text of at most 1024 characters");
                regex_t re;
                if (regcomp(&re, asText(b).c_str(), REG_EXTENDED | REG_NOSUB) != 0)
                    fail("bad pattern \"" + asText(b) + "\"");
                bool match = regexec(&re, asText(a).c_str(), 0, nullptr, 0) == 0;
                regfree(&re);
                return boolean(match);
            }
            int c;
            if (!a.isString && !b.isString)
                c = a.number < b.number ? -1 : a.number > b.number ? 1 : 0;
            else
                c = asText(a).compare(asText(b));
            if (o == "==") return boolean(c == 0);
            if (o == "!=") return boolean(c != 0);
            if (o == "<=") return boolean(c <= 0);
            if (o == ">=") return boolean(c >= 0);
            if (o == "<") return boolean(c < 0);
            return boolean(c > 0);
        }
        return a;
    }
    ConditionValue primary() {
        skipSpace();
        if (i_ >= s_.size()) fail("ends where a value should be");
        char c = s_[i_];
        if (c == '(') {
            ++i_;
            if (++depth_ > 100) fail("nested too deeply");
            ConditionValue v = orExpr();
            --depth_;
            if (!accept(")")) fail("missing )");
            return v;
        }
        if (c == '\'' || c == '"') {
            size_t end = s_.find(c, i_ + 1);
            if (end == std::string::npos) fail("unterminated string");
            ConditionValue v{true, 0, s_.substr(i_ + 1, end - i_ - 1)};
            i_ = end + 1;
            return v;
        }
        if (c == '$') {
            ++i_;
            bool braced = i_ < s_.size() && s_[i_] == '{';
            if (braced) ++i_;
            size_t start = i_;
            while (i_ < s_.size() && (std::isalnum(static_cast<unsigned char>(s_[i_])) ||
                                      s_[i_] == '_' || s_[i_] == ':' || s_[i_] == '.'))
                ++i_;
            std::string name = s_.substr(start, i_ - start);
            if (name.empty()) fail("$ without a name");
            if (braced && !accept("}")) fail("missing }");
            std::optional<ConditionValue> v = lookup_(name);
            return v ? *v : ConditionValue{true, 0, ""};
        }
        if (std::isdigit(static_cast<unsigned char>(c)) || c == '-' || c == '+' || c == '.') {
            char *end = nullptr;
            double v = std::strtod(s_.c_str() + i_, &end);
            if (end == s_.c_str() + i_) fail("bad number");
            i_ = size_t(end - s_.c_str());
            return {false, v, ""};
        }
        // Bare words: true and false, or a string (PRMan accepts unquoted names).
        size_t start = i_;
        while (i_ < s_.size() &&
               (std::isalnum(static_cast<unsigned char>(s_[i_])) || s_[i_] == '_'))
            ++i_;
        if (i_ == start) fail("unexpected \"" + s_.substr(i_) + "\"");
        std::string word = s_.substr(start, i_ - start);
        if (word == "true") return boolean(true);
        if (word == "false") return boolean(false);
        return {true, 0, word};
    }

    const std::string &s_;
    const ConditionLookup &lookup_;
    size_t i_ = 0;
    int depth_ = 0;
};

}  // namespace

bool evaluateCondition(const std::string &expression, const ConditionLookup &lookup) {
    return ConditionParser(expression, lookup).parse();
}

}  // namespace penumbra
