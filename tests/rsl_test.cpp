// The shading language: operators, control flow under varying masks, functions with output
// parameters, derivatives on grids, the library, compile errors, and the standard shaders'
// RSL twins against the built-ins.
#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>

#include "helpers.h"
#include "shading/context.h"
#include "shading/rsl/compiler.h"
#include "shading/rsl/lexer.h"
#include "shading/rsl/library.h"
#include "shading/rsl/noise.h"
#include "shading/rsl/parser.h"
#include "shading/rsl/rslshader.h"
#include "shading/texture.h"

using namespace penumbra;
using namespace penumbra::test;

namespace {

// A flat grid of (nu + 1) x (nv + 1) points over u, v in [0,1] on the plane z = 1, facing -z.
struct TestGrid {
    int nu, nv, n;
    std::vector<Vec3> P, N, I, dPdu, dPdv;
    std::vector<float> u, v, s, t, zero;
    std::vector<Color> Cs, Os, Ci, Oi;
    TestGrid(int nu_, int nv_) : nu(nu_), nv(nv_), n((nu_ + 1) * (nv_ + 1)) {
        for (int j = 0; j <= nv; ++j)
            for (int i = 0; i <= nu; ++i) {
                float uu = float(i) / float(nu), vv = float(j) / float(nv);
                P.emplace_back(2 * uu, 3 * vv, 1);
                N.emplace_back(0, 0, -1);
                I.emplace_back(2 * uu, 3 * vv, 1);
                dPdu.emplace_back(2, 0, 0);
                dPdv.emplace_back(0, 3, 0);
                u.push_back(uu), v.push_back(vv), s.push_back(uu), t.push_back(vv);
            }
        zero.assign(size_t(n), 0.0f);
        Cs.assign(size_t(n), Color(1.0f)), Os.assign(size_t(n), Color(1.0f));
        Ci.assign(size_t(n), Color(0.0f)), Oi.assign(size_t(n), Color(0.0f));
    }
    ShadingBatch batch() {
        ShadingBatch b;
        b.size = n;
        b.P = P.data(), b.N = N.data(), b.Ng = N.data(), b.I = I.data();
        b.dPdu = dPdu.data(), b.dPdv = dPdv.data();
        b.u = u.data(), b.v = v.data(), b.s = s.data(), b.t = t.data();
        b.dsdx = b.dtdx = b.dsdy = b.dtdy = zero.data();
        b.Cs = Cs.data(), b.Os = Os.data(), b.Ci = Ci.data(), b.Oi = Oi.data();
        b.gridNu = nu, b.gridNv = nv;
        return b;
    }
};

std::shared_ptr<const rsl::ShaderSource> sourceOf(const std::string &text) {
    return std::make_shared<rsl::ShaderSource>(rsl::parse(text, "test.sl"), "test.sl", 0);
}

// Runs a surface shader's source on the grid; Ci is left in grid.Ci.
void shade(const std::string &text, TestGrid &grid, const ParamList &params = {},
           const LightList &lights = {}) {
    auto source = sourceOf(text);
    auto program = source->program(rsl::shadersIn(source->unit())[0]->name);
    auto surface = rsl::makeRslSurface(source, program, rsl::bindParams(*program, params, nullptr),
                                       nullptr, {});
    Diagnostics quiet;
    TextureService textures(quiet);
    ShadingBatch b = grid.batch();
    ShadingContext ctx{lights, textures};
    surface->shade(b, ctx);
}

// The message of the compile error the source raises, with its FILE:LINE:COL.
std::string compileError(const std::string &text) {
    try {
        auto source = sourceOf(text);
        for (const rsl::FunctionDef *d : rsl::shadersIn(source->unit())) source->program(d->name);
    } catch (const rsl::CompileError &e) {
        return e.what();
    }
    return "";
}

}  // namespace

TEST_CASE("RSL operators match C++ on a grid of inputs", "[rsl]") {
    TestGrid g(7, 5);
    shade(R"(surface t() {
        float a = u * 3 - 1, b = v + 0.25;
        point p = point(a, b, a * b);
        vector q = vector(b, -a, 2);
        float d = p . q;
        vector c = p ^ q;
        Ci = color(a / b + (a > b ? 1 : 0), d - xcomp(c) * 2, -(a * b) + zcomp(c) / 4);
    })",
          g);
    for (int i = 0; i < g.n; ++i) {
        float a = g.u[size_t(i)] * 3 - 1, b = g.v[size_t(i)] + 0.25f;
        Vec3 p(a, b, a * b), q(b, -a, 2);
        float d = glm::dot(p, q);
        Vec3 c = glm::cross(p, q);
        CHECK(g.Ci[size_t(i)].x == Approx(a / b + (a > b ? 1 : 0)).margin(1e-5));
        CHECK(g.Ci[size_t(i)].y == Approx(d - c.x * 2).margin(1e-5));
        CHECK(g.Ci[size_t(i)].z == Approx(-(a * b) + c.z / 4).margin(1e-5));
    }
}

TEST_CASE("RSL if, while, for, break and continue under varying masks", "[rsl]") {
    TestGrid g(9, 1);
    shade(R"(surface t() {
        float k = 0, odd = 0, i;
        while (k < 10) {
            if (k >= u * 10) break;
            k += 1;
        }
        for (i = 0; i < 8; i += 1) {
            if (mod(i, 2) == 0) continue;
            if (i > u * 8) break;
            odd += 1;
        }
        float half;
        if (u > 0.5) half = 1; else half = -1;
        Ci = color(k, odd, half);
    })",
          g);
    for (int i = 0; i < g.n; ++i) {
        float u = g.u[size_t(i)];
        float k = 0, odd = 0;
        while (k < 10 && !(k >= u * 10)) k += 1;
        for (int j = 0; j < 8; ++j) {
            if (j % 2 == 0) continue;
            if (float(j) > u * 8) break;
            odd += 1;
        }
        CHECK(g.Ci[size_t(i)].x == k);
        CHECK(g.Ci[size_t(i)].y == odd);
        CHECK(g.Ci[size_t(i)].z == (u > 0.5f ? 1 : -1));
    }
}

TEST_CASE("RSL nested functions, output parameters and early return", "[rsl]") {
    TestGrid g(4, 4);
    shade(R"(
        float clampish(float x; output float was) {
            was = x;
            if (x > 0.5) return 0.5;
            return x;
        }
        surface t() {
            void twice(output float y) { y *= 2; }
            float seen = -1;
            float r = clampish(u, seen);
            twice(r);
            Ci = color(r, seen, 0);
        })",
          g);
    for (int i = 0; i < g.n; ++i) {
        float u = g.u[size_t(i)];
        CHECK(g.Ci[size_t(i)].x == Approx(2 * std::min(u, 0.5f)));
        CHECK(g.Ci[size_t(i)].y == Approx(u));
    }
}

TEST_CASE("RSL arrays: parameter and local initialisers, uniform and varying indices", "[rsl]") {
    TestGrid g(3, 1);
    shade(R"(surface t(float k[3] = {1, 2, 4}; string n[2] = {"a", "b"};) {
        color c[2] = {color(1, 0, 0), color(0, 0, 1)};
        float pick = k[floor(u * 2.99)];
        Ci = color(pick, k[2] + (n[1] == "b" ? 10 : 0), comp(c[1], 2));
    })",
          g);
    const float k[3] = {1, 2, 4};
    for (int i = 0; i < g.n; ++i) {
        CHECK(g.Ci[size_t(i)].x == k[int(std::floor(g.u[size_t(i)] * 2.99f))]);
        CHECK(g.Ci[size_t(i)].y == 14);
        CHECK(g.Ci[size_t(i)].z == 1);
    }
}

TEST_CASE("RSL derivatives on a known grid: Du(u*u), area(P), calculatenormal(P)", "[rsl]") {
    TestGrid g(8, 6);
    shade(R"(surface t() {
        normal n = calculatenormal(P);
        Ci = color(Du(u * u), area(P), zcomp(normalize(n)));
    })",
          g);
    const float du = 1.0f / 8, dv = 1.0f / 6;
    for (int j = 0; j <= 6; ++j)
        for (int i = 0; i <= 8; ++i) {
            size_t k = size_t(j * 9 + i);
            float u = g.u[k];
            // Forward differences (backward at the last column): 2u + du, or 2u - du.
            float expect = i < 8 ? 2 * u + du : 2 * u - du;
            CHECK(g.Ci[k].x == Approx(expect).margin(1e-4));
            CHECK(g.Ci[k].y ==
                  Approx(du * dv * glm::length(glm::cross(Vec3(2, 0, 0), Vec3(0, 3, 0))))
                      .epsilon(1e-4));
            CHECK(g.Ci[k].z == Approx(-1.0f).margin(1e-5));  // along Ng
        }
}

TEST_CASE("RSL noise lies in [0,1], pnoise repeats with its period, cellnoise is constant per cell",
          "[rsl]") {
    float lo = 1, hi = 0, sum = 0;
    int count = 0;
    for (int k = 0; k < 20000; ++k) {
        float p[3] = {float(k) * 0.137f, float(k % 97) * 0.291f, float(k % 13) * 0.77f};
        float n = rsl::gradientNoise(3, p, nullptr, 0);
        lo = std::min(lo, n), hi = std::max(hi, n), sum += n, ++count;
        int period[3] = {4, 3, 5};
        float q[3] = {p[0] + 4, p[1] + 3, p[2] - 5};
        // (p + 4 rounds in float: the same lattice point, a hair apart.)
        CHECK(rsl::gradientNoise(3, p, period, 0) ==
              Approx(rsl::gradientNoise(3, q, period, 0)).margin(1e-3));
    }
    CHECK(lo >= 0);
    CHECK(hi <= 1);
    CHECK(hi - lo > 0.5f);  // it spans most of the range
    CHECK(sum / float(count) == Approx(0.5).margin(0.03));
    float a[2] = {3.1f, 7.9f}, b[2] = {3.8f, 7.05f};
    CHECK(rsl::cellNoise(2, a, 0) == rsl::cellNoise(2, b, 0));
    // Through the language: float noise of a point, in range on a grid.
    TestGrid g(10, 10);
    shade("surface t() { Ci = color noise(P * 4); }", g);
    for (const Color &c : g.Ci) CHECK((c.x >= 0 && c.x <= 1 && c.y >= 0 && c.z <= 1));
}

TEST_CASE("RSL spline: catmull-rom meets its interior knots, the array form is the list form",
          "[rsl]") {
    TestGrid g(8, 1);
    shade(R"(surface t() {
        float knots[5] = {7, 0, 2, 1, 9};
        float list = spline(u, 7, 0, 2, 1, 9);
        color c = spline("linear", u, color(0), color(0), color(1, 2, 3), color(0));
        Ci = color(list, spline(u, knots), comp(c, 2));
    })",
          g);
    for (int i = 0; i < g.n; ++i) {
        float u = g.u[size_t(i)];
        // Two segments over the knots 0, 2, 1: u = 0, 0.5, 1 land on them.
        if (u == 0.0f) CHECK(g.Ci[size_t(i)].x == Approx(0.0f).margin(1e-6));
        if (u == 0.5f) CHECK(g.Ci[size_t(i)].x == Approx(2.0f));
        if (u == 1.0f) CHECK(g.Ci[size_t(i)].x == Approx(1.0f));
        CHECK(g.Ci[size_t(i)].y == g.Ci[size_t(i)].x);
        // Linear over the interior values 0 and 3 (the blue component).
        CHECK(g.Ci[size_t(i)].z == Approx(3 * u).margin(1e-5));
    }
}

TEST_CASE("RSL compile errors name FILE:LINE:COL and what is wrong", "[rsl]") {
    CHECK_THAT(compileError("surface t() {\n  Ci = 1\n}"),
               Catch::Contains("test.sl:3:1: error: syntax error: expected ';'"));
    CHECK_THAT(compileError("surface t() {\n  Ci = nothing;\n}"),
               Catch::Contains("test.sl:2:8: error: undefined name 'nothing'"));
    CHECK_THAT(compileError("surface t() { Ci = mix(1, 2); }"),
               Catch::Contains("no version of 'mix' takes (float, float)"));
    CHECK_THAT(compileError("surface t() { uniform float k = u; Ci = k; }"),
               Catch::Contains("a varying value assigned to the uniform variable 'k'"));
    CHECK_THAT(compileError("float f(float x) { x = 1; }\nsurface t() { Ci = f(u); }"),
               Catch::Contains("missing return in 'f'"));
    CHECK_THAT(compileError("float f(float x) { return f(x); }\nsurface t() { Ci = f(u); }"),
               Catch::Contains("recursion"));
    CHECK_THAT(compileError("surface t() { Ci = color \"lab\" (1, 0, 0); }"),
               Catch::Contains("unknown colour space \"lab\""));
    CHECK_THAT(compileError("class c { }"), Catch::Contains("RSL 2.0 classes"));
    CHECK_THAT(compileError("surface t() { break; }"), Catch::Contains("break 1 outside 1 loop"));
    // An include that is not there, through the preprocessor.
    Scratch scratch("rsl-include");
    std::ofstream(scratch.path("inc.sl")) << "#include \"missing.h\"\nsurface t() { Ci = 1; }\n";
    rsl::ShaderLibrary library;
    try {
        library.load(scratch.path("inc.sl"));
        FAIL("no error");
    } catch (const rsl::CompileError &e) {
        CHECK_THAT(e.what(), Catch::Contains("inc.sl:1:"));
        CHECK_THAT(e.what(), Catch::Contains("missing.h"));
    }
}

TEST_CASE("Hostile shader sources end in FILE:LINE errors, not crashes", "[rsl]") {
    // Each once crashed the compiler: the parser's stack, libmcpp's line buffer, a register of
    // billions of floats.
    const std::string deep =
        "surface t() { Ci = " + std::string(20000, '(') + "1" + std::string(20000, ')') + "; }";
    CHECK_THAT(compileError(deep),
               Catch::Contains("test.sl:1:") && Catch::Contains("nested more than"));
    std::string sum = "surface t() { Ci = 1";
    for (int k = 0; k < 5000; ++k) sum += "\n + 1";
    CHECK_THAT(compileError(sum + "; }"), Catch::Contains("operators deep"));
    CHECK_THAT(compileError("surface t() { float a[2000000000]; Ci = a[0]; }"),
               Catch::Contains("test.sl:1:23: error: an array longer than 4096 elements"));
    Scratch scratch("rsl-hostile");
    // The shader fuzzer's first finding: libmcpp compares this name against a shorter macro's
    // with memcmp over the name's length (see renderer/cli/sanitizerhooks.h).
    std::ofstream(scratch.path("longname.sl")) << "s" << std::string(53, 'P') << "urface\n";
    try {
        rsl::ShaderLibrary().load(scratch.path("longname.sl"));
        FAIL("no error");
    } catch (const rsl::CompileError &e) {
        CHECK_THAT(e.what(), Catch::Contains("longname.sl:1:"));
    }
    std::string line = "surface t() { Ci = 1";
    for (int k = 0; k < 20000; ++k) line += " + 1 \\\n";
    std::ofstream(scratch.path("long.h")) << line << "; }\n";
    std::ofstream(scratch.path("long.sl")) << "#include \"long.h\"\n";
    rsl::ShaderLibrary library;
    try {
        library.load(scratch.path("long.sl"));
        FAIL("no error");
    } catch (const rsl::CompileError &e) {
        CHECK_THAT(e.what(), Catch::Contains("long.h:1:1: error: a line longer than"));
    }
}

TEST_CASE("RSL library functions take any float: huge, infinite and NaN arguments", "[rsl]") {
    // The shader fuzzer's second finding: noise of 3e9 converted its cell to int (undefined);
    // a NaN spline parameter or array index did the same, and then indexed out of range.
    TestGrid grid(4, 4);
    shade(
        "surface t() {\n  float big = 1e30 * 1e30;\n  float nan = big - big;\n"
        "  float a[3] = {1, 2, 3};\n"
        "  float n = noise(point(1e30 * u, -3e9, nan)), p = pnoise(3e9 * v, 7);\n"
        "  float s = spline(nan, 0, 1, 2, 3) + spline(big, 0, 1, 2, 3);\n"
        "  float c = cellnoise(3e9 * v);\n"
        "  Ci = color(n + p, s, a[big] + a[nan] + a[-big] + c);\n}\n",
        grid);
    for (const Color &c : grid.Ci) {
        CHECK(c.x >= 0);
        CHECK(c.x <= 2);
        CHECK(std::isfinite(c.y));
        CHECK(c.z >= 5);  // a[2] + a[0] + a[0], and cellnoise in [0, 1)
        CHECK(c.z < 6);
    }
}

TEST_CASE("RSL preprocessor: function-like macros and includes", "[rsl]") {
    Scratch scratch("rsl-pp");
    std::ofstream(scratch.path("defs.h")) << "#define SQUARE(x) ((x) * (x))\n#define HALF 0.5\n";
    std::ofstream(scratch.path("pp.sl"))
        << "#include \"defs.h\"\nsurface pp() {\n#ifdef HALF\n  Ci = SQUARE(u) * HALF;\n#else\n"
           "  Ci = 7;\n#endif\n}\n";
    rsl::ShaderLibrary library;
    auto source = library.load(scratch.path("pp.sl"));
    auto program = source->program("pp");
    auto surface = rsl::makeRslSurface(source, program, {}, nullptr, {});
    TestGrid g(4, 1);
    Diagnostics quiet;
    TextureService textures(quiet);
    LightList lights;
    ShadingBatch b = g.batch();
    ShadingContext ctx{lights, textures};
    surface->shade(b, ctx);
    for (int i = 0; i < g.n; ++i)
        CHECK(g.Ci[size_t(i)].x == Approx(g.u[size_t(i)] * g.u[size_t(i)] * 0.5f));
}

TEST_CASE("RSL standard shaders render the default scene as the built-ins do", "[rsl]") {
    // The RSL twins, from a folder of the user's (so the built-ins do not stand in for them).
    Scratch scratch("rsl-twins");
    for (const auto &e : std::filesystem::directory_iterator(PENUMBRA_SOURCE_DIR "/shaders"))
        std::filesystem::copy_file(e.path(), scratch.dir / e.path().filename());
    std::string scene = readText(PENUMBRA_SOURCE_DIR "/scenes/default.rib");
    // Smaller and without its texture, so the test is quick and needs no file.
    auto replace = [&](const std::string &from, const std::string &to) {
        size_t at = scene.find(from);
        REQUIRE(at != std::string::npos);
        scene.replace(at, from.size(), to);
    };
    replace("Format 640 360 1", "Format 160 90 1");
    replace("\"texturename\" \"checker.tex\" ", "");
    std::string withRsl =
        "Option \"searchpath\" \"string shader\" [\"" + scratch.dir.string() + "\"]\n" + scene;
    for (HiderKind hider : bothHiders) {
        INFO(hiderName(hider));
        FrameResult a = renderRib(scene, 2, 0, hider), b = renderRib(withRsl, 2, 0, hider);
        double sum = 0;
        int count = 0;
        for (int y = 0; y < 90; ++y)
            for (int x = 0; x < 160; ++x)
                for (int c = 0; c < 3; ++c) {
                    double d = a.film->pixel(x, y)[c] - b.film->pixel(x, y)[c];
                    sum += d * d, ++count;
                }
        double rms = std::sqrt(sum / count);
        INFO("RMS " << rms);
        CHECK(rms < 1e-4);
        // And the image is not black: something was lit.
        CHECK(channelSum(*b.film, 0) > 100);
    }
}

TEST_CASE("penumbra shader --info prints parameter defaults", "[rsl]") {
    auto source = sourceOf(
        "light l(float intensity = 1; color lightcolor = 1; string map = \"a.tex\"; float k;\n"
        "        color c = color(0.5, 0.25, 1); point from = point \"shader\" (0, 0, 0);) {\n"
        "  illuminate(from) Cl = intensity * lightcolor * c * k;\n}\n");
    auto program = source->program("l");
    std::vector<std::string> got;
    for (const rsl::Parameter &p : program->params) got.push_back(rsl::defaultText(*program, p));
    CHECK(got ==
          std::vector<std::string>{"1", "[1 1 1]", "\"a.tex\"", "0", "[0.5 0.25 1]", "(computed)"});
}

TEST_CASE("A shader found by name, one not found, and one that does not compile", "[rsl]") {
    Scratch scratch("rsl-find");
    std::ofstream(scratch.path("glow.sl"))
        << "surface glow(float gain = 2; output varying color aov = 0;) {\n"
           "  aov = color(u, v, 0);\n  Oi = Os; Ci = gain * Cs;\n}\n";
    std::ofstream(scratch.path("broken.sl")) << "surface broken() {\n  Ci = ;\n}\n";
    std::string header = "Option \"searchpath\" \"string shader\" [\"" + scratch.dir.string() +
                         "\"]\nFormat 8 8 1\nProjection \"orthographic\"\nWorldBegin\n";
    {
        auto r = renderRib(header +
                           "Color [0.25 0.5 1]\nSurface \"glow\" \"gain\" [3]\n"
                           "Polygon \"P\" [-2 -2 1  2 -2 1  2 2 1  -2 2 1]\nWorldEnd\n");
        CHECK(r.film->pixel(4, 4)[0] == Approx(0.75f));
        CHECK(r.film->pixel(4, 4)[2] == Approx(3.0f));
    }
    std::ostringstream out;
    Diagnostics diag(&out);
    parseScenes(header + "Surface \"nosuch\"\nSurface \"broken\"\nWorldEnd\n", &diag);
    CHECK_THAT(out.str(),
               Catch::Contains("test.rib:5: warning: surface shader \"nosuch\" not found"));
    CHECK_THAT(out.str(), Catch::Contains("test.rib:6: error: shader \"broken\" does not compile"));
    CHECK_THAT(out.str(), Catch::Contains("broken.sl:2:"));
    CHECK(diag.errorCount() == 1);
}

TEST_CASE("A shader loop past Option \"limits\" \"shaderloop\" ends the frame at its line",
          "[rsl]") {
    Scratch scratch("rsl-loop");
    std::ofstream(scratch.path("spin.sl")) << "surface spin() {\n  float k = 0;\n"
                                              "  while (k < 1) { Ci = 1; }\n}\n";
    std::string rib = "Option \"searchpath\" \"string shader\" [\"" + scratch.dir.string() +
                      "\"]\nOption \"limits\" \"shaderloop\" [1000]\nFormat 4 4 1\n"
                      "Projection \"orthographic\"\nWorldBegin\nSurface \"spin\"\n"
                      "Polygon \"P\" [-2 -2 1  2 -2 1  2 2 1  -2 2 1]\nWorldEnd\n";
    try {
        renderRib(rib);
        FAIL("the frame rendered");
    } catch (const RibError &e) {
        CHECK(e.where().str() == scratch.path("spin.sl") + ":3");
        CHECK_THAT(e.what(), Catch::Contains("a loop ran past 1000 iterations"));
    }
}

TEST_CASE("RSL light shaders: illuminate cones and illuminance categories", "[rsl]") {
    Scratch scratch("rsl-lights");
    std::ofstream(scratch.path("beam.sl"))
        << "light beam(float intensity = 1; string __category = \"key\";) {\n"
           "  illuminate(point \"shader\" (0, 0, 0), vector \"shader\" (0, 0, 1), radians(10))\n"
           "    Cl = intensity;\n}\n";
    std::ofstream(scratch.path("keyonly.sl"))
        << "surface keyonly(string cat = \"key\";) {\n  color c = 0;\n"
           "  illuminance(cat, P) { c += Cl; }\n  Oi = 1; Ci = c;\n}\n";
    std::string header =
        "Option \"searchpath\" \"string shader\" [\"" + scratch.dir.string() +
        "\"]\nFormat 21 1 1\nProjection \"orthographic\"\nScreenWindow -10.5 10.5 -0.5 0.5\n"
        "PixelSamples 1 1\nPixelFilter \"box\" 1 1\nWorldBegin\n"
        "LightSource \"beam\" 1 \"intensity\" [2]\n";
    std::string quad =
        "Polygon \"P\" [-10.5 -0.5 10  10.5 -0.5 10  10.5 0.5 10  -10.5 0.5 10]\nWorldEnd\n";
    auto r = renderRib(header + "Surface \"keyonly\"\n" + quad);
    // tan(10 degrees) * 10 = 1.76: pixels within that of the axis are lit, the rest are not.
    CHECK(r.film->pixel(10, 0)[0] == Approx(2.0f));
    CHECK(r.film->pixel(11, 0)[0] == Approx(2.0f));
    CHECK(r.film->pixel(13, 0)[0] == 0.0f);
    CHECK(r.film->pixel(0, 0)[0] == 0.0f);
    auto other = renderRib(header + "Surface \"keyonly\" \"cat\" \"-key\"\n" + quad);
    CHECK(other.film->pixel(10, 0)[0] == 0.0f);
}

TEST_CASE(
    "RSL message passing: lightsource() reads the light's parameters, __nondiffuse lights "
    "give no diffuse()",
    "[rsl]") {
    Scratch scratch("rsl-messages");
    std::ofstream(scratch.path("taglight.sl"))
        << "light taglight(float intensity = 1; output float tag = 0; float __nondiffuse = 0;) {\n"
           "  illuminate(point \"shader\" (0, 0, 0)) Cl = intensity;\n}\n";
    std::ofstream(scratch.path("tagsum.sl"))
        << "surface tagsum() {\n  float sum = 0, missing = 0;\n"
           "  illuminance(P) {\n    float t = 0;\n"
           "    if (lightsource(\"tag\", t) == 1) sum += t;\n"
           "    if (lightsource(\"nosuch\", t) == 1) missing += 1;\n  }\n"
           "  Oi = 1; Ci = color(sum, missing, 0);\n}\n";
    std::ofstream(scratch.path("lambert.sl"))
        << "surface lambert() {\n  normal Nf = faceforward(normalize(N), I);\n"
           "  Oi = 1; Ci = diffuse(Nf);\n}\n";
    std::string header = "Option \"searchpath\" \"string shader\" [\"" + scratch.dir.string() +
                         "\"]\nFormat 1 1 1\nProjection \"orthographic\"\n"
                         "ScreenWindow -0.5 0.5 -0.5 0.5\nPixelSamples 1 1\n"
                         "PixelFilter \"box\" 1 1\nWorldBegin\n"
                         "LightSource \"taglight\" 1 \"intensity\" [2] \"tag\" [3] "
                         "\"__nondiffuse\" [1]\n"
                         "LightSource \"taglight\" 2 \"intensity\" [5] \"tag\" [4]\n";
    std::string quad = "Polygon \"P\" [-1 -1 10  1 -1 10  1 1 10  -1 1 10]\nWorldEnd\n";
    auto tags = renderRib(header + "Surface \"tagsum\"\n" + quad);
    CHECK(tags.film->pixel(0, 0)[0] == Approx(7.0f));  // 3 + 4: each light's own tag
    CHECK(tags.film->pixel(0, 0)[1] == 0.0f);          // a parameter no light has
    auto lit = renderRib(header + "Surface \"lambert\"\n" + quad);
    // The first light is __nondiffuse: 5 (times the cosine across the pixel), not 2 + 5.
    CHECK(lit.film->pixel(0, 0)[0] == Approx(5.0f).epsilon(0.02));
}

TEST_CASE("RSL attribute() and option() read the renderer's values", "[rsl]") {
    Scratch scratch("rsl-queries");
    std::ofstream(scratch.path("ask.sl"))
        << "surface ask() {\n  string id = \"\";\n  float rate = 0, level = 0, nothing = 5;\n"
           "  float format[3] = {0, 0, 0};\n"
           "  float named = attribute(\"identifier:name\", id);\n"
           "  attribute(\"ShadingRate\", rate);\n  attribute(\"user:level\", level);\n"
           "  option(\"Format\", format);\n"
           "  float none = attribute(\"no:such\", nothing);\n"
           "  Oi = 1;\n  Ci = color(named * (id == \"hero\" ? 1 : 0) + none, rate,\n"
           "                format[0] + level + nothing);\n}\n";
    auto r = renderRib("Option \"searchpath\" \"string shader\" [\"" + scratch.dir.string() +
                       "\"]\nFormat 2 1 1\nProjection \"orthographic\"\n"
                       "ScreenWindow -1 1 -0.5 0.5\nPixelSamples 1 1\nPixelFilter \"box\" 1 1\n"
                       "WorldBegin\nAttribute \"identifier\" \"name\" [\"hero\"]\n"
                       "ShadingRate 0.5\nAttribute \"user\" \"float level\" [7]\n"
                       "Surface \"ask\"\n"
                       "Polygon \"P\" [-2 -2 10  2 -2 10  2 2 10  -2 2 10]\nWorldEnd\n");
    const float *p = r.film->pixel(0, 0);
    CHECK(p[0] == Approx(1.0f));   // found, and the name; the missing attribute returns 0
    CHECK(p[1] == Approx(0.5f));   // ShadingRate
    CHECK(p[2] == Approx(14.0f));  // Format's x resolution 2, user:level 7, `nothing` untouched
}

TEST_CASE("A shader's NaN and Inf points are dropped and counted per shader", "[rsl]") {
    Scratch scratch("rsl-nan");
    std::ofstream(scratch.path("blowup.sl"))
        << "surface blowup() {\n  float z = u - u;\n  Oi = 1;\n"
           "  Ci = (s < 0.5) ? color(pow(z, -1)) : color(1);\n}\n";
    auto r = renderRib("Option \"searchpath\" \"string shader\" [\"" + scratch.dir.string() +
                       "\"]\nFormat 8 8 1\nProjection \"orthographic\"\n"
                       "PixelFilter \"box\" 1 1\nWorldBegin\nSurface \"blowup\"\n"
                       "Polygon \"P\" [-1 -1 1  1 -1 1  1 1 1  -1 1 1]\nWorldEnd\n");
    REQUIRE(r.stats.nanPoints.size() == 1);
    CHECK(r.stats.nanPoints[0].first == "blowup");
    CHECK(r.stats.nanPoints[0].second > 0);
    for (int x = 0; x < 8; ++x) CHECK(std::isfinite(r.film->pixel(x, 4)[0]));
    CHECK(r.film->pixel(7, 4)[0] == Approx(1.0f));  // s >= 0.5 shades as written
    CHECK_THAT(statsJson({r.stats}), Catch::Contains("\"nan_points_dropped\""));
}

TEST_CASE(
    "RSL derivatives on ray hits come from a stencil of neighbours: the same image in both "
    "hiders",
    "[rsl]") {
    Scratch scratch("rsl-derivatives");
    std::ofstream(scratch.path("derivs.sl"))
        << "surface derivs() {\n  normal n = normalize(calculatenormal(P));\n"
           "  Oi = 1;\n  Ci = color(Du(u), Dv(v), abs(n . normalize(Ng)));\n}\n";
    std::ofstream(scratch.path("bands.sl"))
        << "surface bands(float frequency = 3;) {\n"
           "  float w = filterstep(0, sin(s * frequency * 2 * PI));\n"
           "  Oi = 1;\n  Ci = mix(color(0.1), color(0.9, 0.5, 0.2), w);\n}\n";
    std::string header = "Option \"searchpath\" \"string shader\" [\"" + scratch.dir.string() +
                         "\"]\nFormat 64 64 1\nProjection \"perspective\" \"fov\" [40]\n"
                         "PixelSamples 4 4\nWorldBegin\n";
    // A curved patch, tilted, so that the parameters and the normal change across it.
    std::string patch =
        "Translate 0 0 4\nRotate 30 1 0 0\n"
        "Patch \"bicubic\" \"P\" [-1 -1 0  -0.3 -1 0.4  0.3 -1 0.4  1 -1 0\n"
        "  -1 -0.3 0.3  -0.3 -0.3 0.7  0.3 -0.3 0.7  1 -0.3 0.3\n"
        "  -1 0.3 0.3  -0.3 0.3 0.7  0.3 0.3 0.7  1 0.3 0.3\n"
        "  -1 1 0  -0.3 1 0.4  0.3 1 0.4  1 1 0]\nWorldEnd\n";
    for (HiderKind hider : {HiderKind::Hidden, HiderKind::RayTrace}) {
        INFO((hider == HiderKind::RayTrace ? "raytrace" : "hidden"));
        auto r = renderRib(header + "Surface \"derivs\"\n" + patch, 2, 0, hider);
        const float *c = r.film->pixel(32, 32);
        CHECK(c[0] == Approx(1.0f).epsilon(0.01));  // Du(u)
        CHECK(c[1] == Approx(1.0f).epsilon(0.01));  // Dv(v)
        CHECK(c[2] == Approx(1.0f).epsilon(0.01));  // calculatenormal(P) is along Ng
    }
    // Smooth shading, so that REYES's vertices and the ray tracer's hits see the same bands.
    const std::string bands = "ShadingInterpolation \"smooth\"\nSurface \"bands\"\n" + patch;
    auto reyes = renderRib(header + bands, 2, 0, HiderKind::Hidden);
    auto traced = renderRib(header + bands, 2, 0, HiderKind::RayTrace);
    double sum = 0, count = 0;
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 64; ++x)
            for (int c = 0; c < 3; ++c) {
                double d = reyes.film->pixel(x, y)[c] - traced.film->pixel(x, y)[c];
                sum += d * d, count += 1;
            }
    // Within the two hiders' sampling differences (shading at vertices against at hits).
    INFO("RMS " << std::sqrt(sum / count));
    CHECK(std::sqrt(sum / count) < 0.02);
}
