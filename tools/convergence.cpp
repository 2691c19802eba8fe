// Measures how the hider's error against the analytic answer falls with the sample count, for
// each sampler, on a moving edge and on a defocused edge. Prints a Markdown table.
#include <cmath>
#include <cstdio>
#include <vector>

#include "renderer/hider/hider.h"

using namespace penumbra;

namespace {

double diskCdf(double a) {
    if (a <= -1) return 0;
    if (a >= 1) return 1;
    return 1 - (std::acos(a) - a * std::sqrt(1 - a * a)) / M_PI;
}

// RMS error of pixel coverage over a 64x16 strip, averaged over seeds.
double rmsError(SamplerKind kind, int n, bool motion) {
    const int W = 64, H = 16;
    double total = 0;
    const int seeds = 8;
    for (int seed = 1; seed <= seeds; ++seed) {
        SampleSettings s;
        s.sampler = kind;
        s.nx = s.ny = n;
        s.motion = motion;
        s.shutterClose = motion ? 1 : 0;
        s.lens = !motion;
        s.seed = uint64_t(seed);
        SampleSet set;
        generateSamples(s, PixelRect{0, 0, W, H}, set);
        HiderSettings hs;
        const float coc = 16;
        if (!motion) {
            hs.depthOfField = true;
            hs.invFocalDistance = 1;
            hs.lensScaleX = hs.lensScaleY = coc / 0.5f;  // CoC radius 16 px at depth 2
        }
        Hider hider(hs, set);
        // A half-plane x > L; moving from 16 to 48, or defocused about 32. The edge is
        // slanted so that pixels see different sub-pixel positions.
        std::vector<Vec3> k0 = {Vec3(16, -50, 2), Vec3(2000, -50, 2), Vec3(16 + 0.2f * 100, 50, 2),
                                Vec3(2000, 50, 2)};
        std::vector<Vec3> k1 = k0;
        for (Vec3 &p : k1)
            if (p.x < 1000) p.x += 32;
        std::vector<Vec3> still = k0;
        for (Vec3 &p : still)
            if (p.x < 1000) p.x += 16;
        std::vector<Color> C(4, Color(1.0f));
        MicroGrid g;
        g.nu = g.nv = 1;
        g.Ci = g.Oi = C.data();
        if (motion) {
            g.keyTimes = {0, 1};
            g.positions = {k0.data(), k1.data()};
        } else {
            g.positions = {still.data()};
        }
        hider.insert(g);
        hider.resolve();
        double e = 0;
        for (int py = 0; py < H; ++py)
            for (int px = 0; px < W; ++px) {
                double measured = 0;
                for (int k = 0; k < set.perPixel; ++k)
                    measured += hider.alpha(set.pixelIndex(px, py) * set.perPixel + k);
                measured /= set.perPixel;
                // Analytic: integrate over the pixel (and the shutter or the lens CDF).
                double truth = 0;
                const int M = 32;
                for (int j = 0; j < M; ++j)
                    for (int i = 0; i < M; ++i) {
                        double x = px + (i + 0.5) / M, y = py + (j + 0.5) / M;
                        double edge = 16 + 0.2 * (y + 50);  // L at time 0
                        if (motion)
                            truth += std::clamp((x - edge) / 32, 0.0, 1.0);
                        else
                            truth += diskCdf((x - (edge + 16)) / coc);
                    }
                truth /= M * M;
                e += (measured - truth) * (measured - truth);
            }
        total += std::sqrt(e / (W * H));
    }
    return total / seeds;
}

}  // namespace

int main() {
    std::printf(
        "| effect | sampler | N=1 | N=4 | N=16 | N=64 | N=256 | slope "
        "|\n|---|---|---|---|---|---|---|---|\n");
    for (bool motion : {true, false})
        for (SamplerKind kind : {SamplerKind::Stratified, SamplerKind::Sobol}) {
            std::vector<double> err;
            for (int n : {1, 2, 4, 8, 16}) err.push_back(rmsError(kind, n, motion));
            double slope = std::log(err[4] / err[1]) / std::log(256.0 / 4.0);
            std::printf("| %s | %s | %.4f | %.4f | %.4f | %.4f | %.4f | N^%.2f |\n",
                        motion ? "motion" : "defocus",
                        kind == SamplerKind::Sobol ? "sobol" : "stratified", err[0], err[1], err[2],
                        err[3], err[4], slope);
        }
}
