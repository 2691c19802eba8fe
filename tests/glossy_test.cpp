// Gloss: the sampled lobe is the highlight's distribution, and the white furnace holds.
#include <catch2/catch.hpp>

#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include <filesystem>

#include "renderer/util/random.h"
#include "scratch.h"
#include "shading/sampling.h"
#include "shading/surface.h"
#include "shading/texture.h"
#include "shading_helpers.h"

using namespace penumbra;
namespace fs = std::filesystem;

namespace {

std::string latlong(const std::string &name, bool halfBright) {
    static const penumbra::test::Scratch scratch("glossy");  // its maps outlive the call
    const fs::path &dir = scratch.dir;
    OIIO::ImageBuf img(OIIO::ImageSpec(128, 64, 3, OIIO::TypeDesc::FLOAT));
    float grey[3] = {0.7f, 0.7f, 0.7f}, black[3] = {0, 0, 0};
    OIIO::ImageBufAlgo::fill(img, grey);
    if (halfBright) OIIO::ImageBufAlgo::fill(img, black, OIIO::ROI(0, 64, 0, 64));
    std::string src = (dir / (name + ".tif")).string(), out = (dir / (name + ".env")).string();
    REQUIRE(img.write(src));
    OIIO::ImageSpec config;
    REQUIRE(OIIO::ImageBufAlgo::make_texture(OIIO::ImageBufAlgo::MakeTxEnvLatl, src, out, config));
    return out;
}

// One point facing the viewer (N = -z, I = +z), shaded by glossy with only its reflection, or
// by glass with only its transmission.
Color shadePoint(const std::string &surface, const std::string &env, float roughness, Vec3 N) {
    ParamList p;
    auto add = [&](const char *name, float v) {
        Param q;
        q.name = name;
        q.floats = {v};
        p.params.push_back(q);
    };
    bool glass = surface == "glass";
    add("Ka", 0), add("Kd", 0), add("Ks", 0), add("Kr", glass ? 0 : 1), add("Kt", glass ? 1 : 0);
    add("roughness", roughness), add("samples", 64);
    Param e;
    e.name = "envname";
    e.strings = {env};
    p.params.push_back(e);
    return test::shadeOnePoint(surface, p, LightList{}, Vec3(0.1f, 0.2f, 3), N, Color(1.0f));
}

Color reflect(const std::string &env, float roughness, Vec3 N = Vec3(0, 0, -1)) {
    return shadePoint("glossy", env, roughness, N);
}

}  // namespace

TEST_CASE("white furnace: a uniform environment comes back unchanged at every roughness") {
    std::string env = latlong("uniform", false);
    for (float r : {0.01f, 0.05f, 0.2f, 0.5f, 1.0f}) {
        INFO("roughness " << r);
        Color c = reflect(env, r);
        CHECK(c.x == Approx(0.7f).epsilon(0.01));
        CHECK(c.z == Approx(0.7f).epsilon(0.01));
        // Grazing normals too (lobe directions below the surface fold back above it).
        CHECK(reflect(env, r, glm::normalize(Vec3(0.9f, 0, -0.2f))).y ==
              Approx(0.7f).epsilon(0.01));
    }
}

TEST_CASE("the sampled lobe has the highlight's distribution (moments of cos theta_h)") {
    for (float roughness : {0.02f, 0.1f, 0.5f}) {
        float n = lobeExponent(roughness, SpecularConvention::RI32);
        Rng rng(5);
        double m1 = 0, m2 = 0;
        const int N = 200000;
        for (int i = 0; i < N; ++i) {
            Vec3 h = sampleLobeHalfVector(rng.uniform(), rng.uniform(), n);
            REQUIRE(glm::length(h) == Approx(1).margin(1e-4));
            m1 += h.z / N;
            m2 += h.z * h.z / N;
        }
        // Density (n+1) c^n over c = cos(theta_h): E[c] = (n+1)/(n+2), E[c^2] = (n+1)/(n+3).
        INFO("roughness " << roughness);
        CHECK(m1 == Approx((n + 1) / (n + 2)).epsilon(0.002));
        CHECK(m2 == Approx((n + 1) / (n + 3)).epsilon(0.003));
    }
}

TEST_CASE("gloss blurs the reflection in proportion to roughness") {
    // The environment is dark for s < 1/2, bright elsewhere; its s = 0 seam, an edge between the
    // two, lies straight back toward the viewer. Tilted to mirror the view half a radian past
    // that edge into the dark side, a sharp surface sees dark only; rougher lobes reach further
    // across the edge.
    std::string env = latlong("half", true);
    Vec3 N = glm::normalize(Vec3(std::sin(0.25f), 0, -std::cos(0.25f)));
    float sharp = reflect(env, 0.002f, N).x, medium = reflect(env, 0.1f, N).x,
          rough = reflect(env, 0.8f, N).x;
    CHECK(sharp < 0.02f);
    CHECK(medium > sharp);
    CHECK(rough > medium);
    CHECK(rough < 0.7f);
}

TEST_CASE(
    "translucency: transmission is sharp at roughness 0, blurred with roughness, energy kept") {
    std::string uniform = latlong("uniform", false), half = latlong("half", true);
    for (float r : {0.0f, 0.1f, 0.6f, 4.0f}) {
        INFO("roughness " << r);
        CHECK(shadePoint("glass", uniform, r, Vec3(0, 0, -1)).x == Approx(0.7f).epsilon(0.01));
    }
    // Seen straight on, the refracted direction is straight through (+z, s = 1/2: the edge between
    // dark and bright). Tilted, at roughness 0 it stays on one side; rough glass (roughness 4:
    // a lobe cos^2 under the default convention) mixes both.
    Vec3 N = glm::normalize(Vec3(std::sin(0.6f), 0, -std::cos(0.6f)));
    float sharp = shadePoint("glass", half, 0, N).x, rough = shadePoint("glass", half, 4.0f, N).x;
    CHECK((sharp < 0.02f || sharp > 0.68f));
    CHECK(rough > 0.05f);
    CHECK(rough < 0.65f);
}
