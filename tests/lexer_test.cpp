#include <catch2/catch.hpp>

#include "renderer/rib/lexer.h"
#include "renderer/rib/parser.h"
#include "scratch.h"

#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

using namespace penumbra;

namespace {

std::vector<Token> lex(const std::string &text) {
    Lexer lexer(text, "t.rib");
    std::vector<Token> out;
    for (Token t = lexer.next(); t.kind != Token::End; t = lexer.next()) out.push_back(t);
    return out;
}

// A stream handing out `step` bytes per read, so that tokens straddle refills.
class Trickle : public RibStream {
  public:
    Trickle(std::string text, size_t step) : text_(std::move(text)), step_(step) {}
    size_t read(char *dst, size_t n) override {
        size_t k = std::min({n, step_, text_.size() - at_});
        std::memcpy(dst, text_.data() + at_, k);
        at_ += k;
        return k;
    }

  private:
    std::string text_;
    size_t step_, at_ = 0;
};

std::vector<Token> lexStream(const std::string &text, size_t step) {
    Lexer lexer(std::make_unique<Trickle>(text, step), "t.rib");
    std::vector<Token> out;
    for (Token t = lexer.next(); t.kind != Token::End; t = lexer.next()) out.push_back(t);
    return out;
}

int errorLine(const std::string &text) {
    try {
        lex(text);
    } catch (const RibError &e) {
        return e.where().line;
    }
    return -1;
}

}  // namespace

TEST_CASE("lexer reads numbers, strings, brackets and names with their lines") {
    auto t = lex("Sphere 1 -1.5e1 .5 [2 3]\n# comment\n  \"a \\\"q\\\" b\" Name2");
    REQUIRE(t.size() == 10);
    CHECK(t[0].kind == Token::Name);
    CHECK(t[0].text == "Sphere");
    CHECK(t[1].number == 1);
    CHECK(t[2].number == -15);
    CHECK(t[3].number == 0.5);
    CHECK(t[4].kind == Token::ArrayBegin);
    CHECK(t[6].number == 3);
    CHECK(t[7].kind == Token::ArrayEnd);
    CHECK(t[8].kind == Token::String);
    CHECK(t[8].text == "a \"q\" b");
    CHECK(t[8].line == 3);
    CHECK(t[9].text == "Name2");
}

TEST_CASE("lexer numbers round exactly as strtod rounds them, signs and extremes included") {
    const char *numbers[] = {"0.1",   "-.5",     "+3",           "+.25",   "5.",
                             "1e-40", "-1e-320", "3.4028234e38", "1E+2",   "0.30000000000000004",
                             "7e-46", "-0",      "123456789012", "2.5e-1", "16777217"};
    // Alone (read at the end of the text) and followed by a space (read where it lies).
    for (std::string tail : {"", " "})
        for (const char *text : numbers) {
            auto t = lex(text + tail);
            REQUIRE(t.size() == 1);
            CHECK(t[0].number == std::strtod(text, nullptr));
            CHECK(std::signbit(t[0].number) == (text[0] == '-'));
        }
    // Too large for a float, or no number at all, even where a prefix would parse.
    for (std::string tail : {"", " "})
        for (const char *bad : {"3.5e38", "1e400", "-", "1e", "+-1", "1.5.2", "--2", "1e+"})
            CHECK_THROWS_AS(lex(bad + tail), RibError);
}

TEST_CASE("lexer reads random decimals bit for bit as strtod does") {
    // Short decimals take a fast path of their own; long ones and wide exponents do not.
    std::mt19937 random(7);
    std::string text;
    std::vector<std::string> numbers;
    for (int i = 0; i < 20000; ++i) {
        std::string n = random() % 2 ? "-" : "";
        int digits = 1 + int(random() % 18), point = int(random() % (digits + 1));
        for (int d = 0; d < digits; ++d) {
            if (d == point) n += '.';
            n += char('0' + random() % 10);
        }
        if (random() % 3 == 0) {
            n += random() % 2 ? 'e' : 'E';
            n += std::to_string(int(random() % 49) - 30);  // within float range
        }
        numbers.push_back(n);
        text += n + (i % 8 == 7 ? "\n" : " ");
    }
    const std::vector<Token> t = lex(text);
    REQUIRE(t.size() == numbers.size());
    int differ = 0;
    for (size_t i = 0; i < t.size(); ++i) {
        double want = std::strtod(numbers[i].c_str(), nullptr);
        differ += std::memcmp(&want, &t[i].number, sizeof want) != 0;
    }
    CHECK(differ == 0);
}

TEST_CASE("lexer tokens are the same however the stream splits the bytes") {
    const std::string text =
        "Patch \"bicubic\" \"P\" [0.125 -1.5e+1 3 .25 16777217]\n"
        "# a comment 1 2 3\nAttributeBegin Translate 0 0 -2.5e-3\n"
        "Sphere 1 -1 1 360 AttributeEnd\n";
    const std::vector<Token> whole = lex(text);
    REQUIRE(whole.size() == 21);
    for (size_t step : {1, 2, 3, 5, 7, 64}) {
        const std::vector<Token> split = lexStream(text, step);
        REQUIRE(split.size() == whole.size());
        for (size_t i = 0; i < whole.size(); ++i) {
            CHECK(split[i].kind == whole[i].kind);
            CHECK(split[i].number == whole[i].number);
            CHECK(split[i].text == whole[i].text);
            CHECK(split[i].line == whole[i].line);
        }
    }
    // A name longer than the limit is an error whether it lies in one chunk or across several.
    const std::string longName(300, 'N');
    CHECK_THROWS_AS(lex(longName + " 1"), RibError);
    CHECK_THROWS_AS(lexStream(longName + " 1", 7), RibError);
}

TEST_CASE("lexer errors carry the line of the fault") {
    CHECK(errorLine("Sphere 1\n\n\"open string") == 3);
    CHECK(errorLine("Sphere 1\n1.2.3") == 2);
    CHECK(errorLine("\n\nSphere 1e999") == 3);
    CHECK(errorLine("Sphere\n\x01") == 2);
    CHECK(errorLine("Sphere\n\xff\xfe") == 2);
    CHECK(errorLine("Sphere 1 -1 1 360") == -1);
}

TEST_CASE("parser groups arguments into requests and rejects broken arrays") {
    std::vector<Request> reqs;
    RibParser parser([&](const Request &r) { reqs.push_back(r); });
    parser.parseText("Format 64 48 1\nSurface \"plastic\" \"Ks\" [0.5]\nColor [1 0 0]", "p.rib");
    REQUIRE(reqs.size() == 3);
    CHECK(reqs[0].name == "Format");
    CHECK(reqs[0].args.size() == 3);
    CHECK(reqs[1].args[2].kind == RibValue::NumberArray);
    CHECK(reqs[2].where.line == 3);
    CHECK(reqs[2].where.file == "p.rib");

    auto lineOf = [](const std::string &text) {
        RibParser p([](const Request &) {});
        try {
            p.parseText(text, "p.rib");
        } catch (const RibError &e) {
            return e.where().line;
        }
        return -1;
    };
    CHECK(lineOf("Color [1 0 0\nSphere 1 -1 1 360") == 1);  // unterminated array
    CHECK(lineOf("Color\n]") == 2);                         // unbalanced bracket
    CHECK(lineOf("\n[1 2]") == 2);                          // value without a request
    CHECK(lineOf("Color [1 \"a\"]") == 1);                  // mixed array
}

TEST_CASE("parser number arrays hold the lexer's numbers and lines, across chunk ends too") {
    // Arrays take a fast path past the tokens: any number, blank, comment or chunk end in them
    // must come out as the tokens say. The file spans several 64 KiB chunks.
    std::mt19937 random(11);
    const char *odd[] = {"+3", "+.5",  "2E1", "1.5e-40", "123456789012345678", "5.",
                         "-0", "1e+2", ".5",  "-.25e3",  "3.4028234e38",       "7e-46"};
    const char *blanks[] = {" ", "  ", "\n", "\t", "\r\n", "\f", " # note 1 2\n"};
    std::string text;
    for (int r = 0; r < 3000; ++r) {
        text += "Patch \"bicubic\" \"P\" [";
        for (int k = 0, n = int(random() % 40); k < n; ++k) {
            text += blanks[random() % 7 == 0 ? random() % 7 : 0];
            if (random() % 9 == 0) {
                text += odd[random() % 12];
                continue;
            }
            text += random() % 2 ? "-" : "";
            text += std::to_string(random() % 100) + "." + std::to_string(random() % 1000);
        }
        text += random() % 2 ? "]\n" : " ] ";
    }
    // The reference: the arrays as the lexer's tokens give them.
    std::vector<std::vector<double>> want;
    std::vector<int> wantLines;
    for (const Token &t : lex(text)) {
        if (t.kind == Token::Name) wantLines.push_back(t.line);
        if (t.kind == Token::ArrayBegin) want.emplace_back();
        if (t.kind == Token::Number) want.back().push_back(t.number);
    }
    const penumbra::test::Scratch scratch("arrays");
    const std::string path = (scratch.dir / "arrays.rib").string();
    std::ofstream(path, std::ios::binary) << text;
    REQUIRE(text.size() > 3 * (64u << 10));
    for (bool fromFile : {false, true}) {
        std::vector<std::vector<double>> got;
        std::vector<int> lines;
        RibParser parser([&](const Request &r) {
            lines.push_back(r.where.line);
            got.push_back(r.args.at(2).numbers);
        });
        if (fromFile)
            parser.parseFile(path);
        else
            parser.parseText(text, "arrays.rib");
        CHECK(lines == wantLines);
        REQUIRE(got.size() == want.size());
        int differ = 0;
        for (size_t i = 0; i < got.size(); ++i)
            differ += got[i].size() != want[i].size() ||
                      (!got[i].empty() && std::memcmp(got[i].data(), want[i].data(),
                                                      got[i].size() * sizeof(double)) != 0);
        CHECK(differ == 0);
    }
    // An array mixing kinds fails at the line of the first string after its numbers.
    RibParser parser([](const Request &) {});
    try {
        parser.parseText("Color [1\n2 3\n\"a\"]", "p.rib");
        FAIL("mixed array accepted");
    } catch (const RibError &e) {
        CHECK(e.where().line == 3);
    }
}

TEST_CASE("ReadArchive: missing and recursive archives are errors, gzip is read") {
    RibParser parser([](const Request &) {});
    CHECK_THROWS_AS(parser.readArchive("does-not-exist.rib", {"x.rib", 4}, {}), RibError);
    std::string dir = std::string(PENUMBRA_SOURCE_DIR) + "/tests/data";
    int count = 0;
    RibParser counting([&](const Request &r) { count += r.name == "Sphere"; });
    counting.parseFile(dir + "/gzipped.rib.gz");
    CHECK(count == 1);
    RibParser recursive([&](const Request &r) {
        if (r.name == "ReadArchive") recursive.readArchive(r.args[0].strings[0], r.where, {});
    });
    try {
        recursive.parseFile(dir + "/recursive.rib");
        FAIL("recursion not detected");
    } catch (const RibError &e) {
        CHECK(std::string(e.what()).find("recursive") != std::string::npos);
        CHECK(e.where().line == 2);
    }
}

namespace {

struct Parsed {
    std::vector<Request> requests;
    int errorLine = -1;
};

Parsed parseWith(const std::string &path, bool pipelined, int throwAt = -1) {
    Parsed out;
    RibParser parser([&](const Request &r) {
        if (int(out.requests.size()) == throwAt) throw std::runtime_error("handler stops");
        out.requests.push_back(r);
    });
    parser.setPipelined(pipelined);
    try {
        parser.parseFile(path);
    } catch (const RibError &e) {
        out.errorLine = e.where().line;
    }
    return out;
}

bool sameRequests(const Parsed &a, const Parsed &b) {
    if (a.requests.size() != b.requests.size() || a.errorLine != b.errorLine) return false;
    for (size_t i = 0; i < a.requests.size(); ++i) {
        const Request &x = a.requests[i], &y = b.requests[i];
        if (x.name != y.name || x.where.line != y.where.line || x.args.size() != y.args.size())
            return false;
        for (size_t k = 0; k < x.args.size(); ++k)
            if (x.args[k].kind != y.args[k].kind || x.args[k].numbers != y.args[k].numbers ||
                x.args[k].strings != y.args[k].strings)
                return false;
    }
    return true;
}

}  // namespace

TEST_CASE("a pipelined parse hands on the same requests, errors and lines, plain or gzip") {
    namespace fs = std::filesystem;
    const penumbra::test::Scratch scratch("pipeline");
    const fs::path &dir = scratch.dir;
    std::mt19937 random(3);
    std::string text = "Format 64 48 1\nWorldBegin\n";
    for (int i = 0; i < 4000; ++i) {
        text += "AttributeBegin\nSurface \"plastic\" \"Ks\" [0.5]\nPatch \"bilinear\" \"P\" [";
        for (int k = 0; k < 12; ++k) {
            text += ' ';
            text += std::to_string(int(random() % 2000) - 1000);
        }
        text += "]\nAttributeEnd\n";
    }
    REQUIRE(text.size() > 4 * RibParser::PipelineBytes);  // large enough to pipeline
    const std::string plain = (dir / "big.rib").string(), zipped = (dir / "big.rib.gz").string();
    std::ofstream(plain, std::ios::binary) << text;
    gzFile gz = gzopen(zipped.c_str(), "wb");
    REQUIRE(gz);
    gzwrite(gz, text.data(), unsigned(text.size()));
    gzclose(gz);

    const Parsed inline_ = parseWith(plain, false);
    CHECK(inline_.requests.size() == 2 + 4 * 4000);
    CHECK(inline_.errorLine == -1);
    CHECK(sameRequests(inline_, parseWith(plain, true)));
    CHECK(sameRequests(inline_, parseWith(zipped, true)));
    CHECK(sameRequests(inline_, parseWith(zipped, false)));

    // A fault near the end: the requests before it are handled, then its line is reported.
    const std::string broken = (dir / "broken.rib").string();
    std::ofstream(broken, std::ios::binary) << text << "Color [1 0 0\nSphere 1 -1 1 360\n";
    const Parsed faulty = parseWith(broken, false);
    CHECK(faulty.errorLine == 2 + 4 * 4000 + 1);
    CHECK(faulty.requests.size() == 2 + 4 * 4000);
    CHECK(sameRequests(faulty, parseWith(broken, true)));

    // A handler that stops the parse stops the lexing thread too (or this test would hang).
    for (bool pipelined : {false, true})
        CHECK_THROWS_AS(parseWith(zipped, pipelined, 1000), std::runtime_error);
}
