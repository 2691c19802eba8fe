// libFuzzer target: shading-language source through the preprocessor (libmcpp), the parser
// and the compiler, then every surface it defines run over a small grid under every light it
// defines. Anything but a clean return or a CompileError / RibError / std::exception is a
// finding: a crash, a sanitizer report, a hang (libFuzzer's -timeout; shader loops stop at a
// low Option "limits" "shaderloop") or an allocation past -rss_limit_mb. Built and run by
// tools/fuzz shader.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "renderer/cli/sanitizerhooks.h"
#include "renderer/util/diagnostics.h"
#include "shading/context.h"
#include "shading/rsl/compiler.h"
#include "shading/rsl/library.h"
#include "shading/texture.h"

using namespace penumbra;

namespace {

// A 5 x 5 grid of points on the plane z = 1, facing the eye at the origin.
struct Grid {
    static constexpr int nu = 4, nv = 4, n = (nu + 1) * (nv + 1);
    std::vector<Vec3> P, N, dPdu, dPdv;
    std::vector<float> u, v, zero;
    std::vector<Color> Cs, Os, Ci, Oi;
    Grid() {
        for (int j = 0; j <= nv; ++j)
            for (int i = 0; i <= nu; ++i) {
                float uu = float(i) / nu, vv = float(j) / nv;
                P.emplace_back(uu - 0.5f, vv - 0.5f, 1), N.emplace_back(0, 0, -1);
                dPdu.emplace_back(1, 0, 0), dPdv.emplace_back(0, 1, 0);
                u.push_back(uu), v.push_back(vv);
            }
        zero.assign(n, 0.0f);
        Cs.assign(n, Color(0.5f)), Os.assign(n, Color(1.0f));
        Ci.assign(n, Color(0.0f)), Oi.assign(n, Color(0.0f));
    }
    ShadingBatch batch() {
        ShadingBatch b;
        b.size = n;
        b.P = P.data(), b.N = b.Ng = N.data(), b.I = P.data();
        b.dPdu = dPdu.data(), b.dPdv = dPdv.data();
        b.u = b.s = u.data(), b.v = b.t = v.data();
        b.dsdx = b.dtdx = b.dsdy = b.dtdy = zero.data();
        b.Cs = Cs.data(), b.Os = Os.data(), b.Ci = Ci.data(), b.Oi = Oi.data();
        b.gridNu = nu, b.gridNv = nv;
        return b;
    }
};

// Where each input is written for the preprocessor, which reads files: one per process.
std::string inputPath() {
    static const std::string path = (std::filesystem::temp_directory_path() /
                                     ("penumbra-shader-fuzz-" + std::to_string(getpid()) + ".sl"))
                                        .string();
    return path;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size) {
    const std::string path = inputPath();
    std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char *>(data), size);
    Diagnostics quiet;
    quiet.setQuiet(true);
    try {
        rsl::ShaderLibrary library;
        auto source = library.load(path);
        std::vector<std::shared_ptr<LightShader>> lights;
        std::vector<std::shared_ptr<SurfaceShader>> surfaces;
        for (const rsl::FunctionDef *d : rsl::shadersIn(source->unit())) {
            auto program = source->program(d->name);
            auto params = rsl::bindParams(*program, {}, nullptr);
            if (program->kind == rsl::ShaderKind::Light)
                lights.push_back(rsl::makeRslLight(source, program, params, Mat4(1.0), &quiet, {}));
            else if (program->kind == rsl::ShaderKind::Surface)
                surfaces.push_back(rsl::makeRslSurface(source, program, params, &quiet, {}));
        }
        LightList list;
        for (const auto &l : lights) list.lights.push_back(l.get());
        TextureService textures(quiet);
        for (const auto &s : surfaces) {
            Grid grid;
            ShadingBatch b = grid.batch();
            ShadingContext ctx{list, textures};
            ctx.shaderLoopLimit = 1000;
            try {
                s->shade(b, ctx);
            } catch (const std::exception &) {
                // A loop past the limit: the frame's error, what a runaway shader should get.
            }
        }
    } catch (const std::exception &) {
        return 0;  // a FILE:LINE:COL compile error
    }
    return 0;
}
