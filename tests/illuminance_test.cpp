// Illuminance: every light's samples, whatever their number and order among ambient lights,
// reach ambient(), diffuse() and specular() as the RenderMan sums over lights say.
#include <catch2/catch.hpp>

#include "shading/illuminance.h"
#include "shading/light.h"
#include "shading/texture.h"

using namespace penumbra;

namespace {

// A light of `samples` samples whose direction and colour depend on the sample and the point
// (unnormalised directions: Illuminance normalises them), or an ambient one.
class PatternLight : public LightShader {
  public:
    PatternLight(int samples, float scale, bool ambient)
        : samples_(samples), scale_(scale), ambient_(ambient) {}
    bool isAmbient() const override { return ambient_; }
    int sampleCount(const ShadingBatch &) const override { return samples_; }
    void illuminate(const ShadingBatch &b, const ShadingContext &, Vec3 *L,
                    Color *Cl) const override {
        for (int k = 0; k < samples_; ++k)
            for (int i = 0; i < b.size; ++i) {
                L[size_t(k) * b.size + i] = direction(k, i);
                Cl[size_t(k) * b.size + i] = colour(k, i);
            }
    }
    Vec3 direction(int k, int i) const {
        return scale_ * Vec3(0.3f * float(k) - 0.4f, 0.2f * float(i) - 0.1f, -1.0f);
    }
    Color colour(int k, int i) const {
        return scale_ * Color(1.0f + float(k), 0.5f + float(i), 0.25f * float(k + i + 1));
    }
    int samples() const { return samples_; }

  private:
    int samples_;
    float scale_;
    bool ambient_;
};

}  // namespace

TEST_CASE("Illuminance sums each light's samples, ambient lights apart, in any order") {
    // Ambient lights first, between and last; a light of one sample and two of several.
    PatternLight ambientA(1, 0.2f, true), ambientB(3, 0.1f, true);
    PatternLight one(1, 1.0f, false), four(4, 0.5f, false), seven(7, 2.0f, false);
    LightList lights;
    lights.lights = {&ambientA, &one, &ambientB, &four, &seven};
    const std::vector<const PatternLight *> directional = {&one, &four, &seven};

    constexpr int n = 5;
    std::vector<Vec3> P(n, Vec3(0.0f));
    ShadingBatch b;
    b.size = n;
    b.P = P.data();
    Diagnostics quiet;
    TextureService textures(quiet);
    ShadingContext ctx{lights, textures};
    Illuminance illum(b, ctx);

    const Vec3 Nf = glm::normalize(Vec3(0.1f, 0.2f, -1.0f)), V(0.0f, 0.0f, -1.0f);
    const float roughness = 0.3f;
    for (int i = 0; i < n; ++i) {
        Color ambient(0.0f), diffuse(0.0f), specular(0.0f);
        // (A light's samples share its light: an ambient one's add up too.)
        for (const PatternLight *light : {&ambientA, &ambientB})
            for (int k = 0; k < light->samples(); ++k) ambient += light->colour(k, i);
        for (const PatternLight *light : directional)
            for (int k = 0; k < light->samples(); ++k) {
                Vec3 Ln = glm::normalize(light->direction(k, i));
                Color Cl = light->colour(k, i);
                if (float c = glm::dot(Ln, Nf); c > 0) diffuse += Cl * c;
                if (glm::dot(Ln, Nf) > 0)
                    specular += Cl * specularLobe(Ln, Nf, V, lobeExponent(roughness, ctx.specular));
            }
        REQUIRE(diffuse.x > 0);
        REQUIRE(specular.x > 0);
        for (int c = 0; c < 3; ++c) {
            CHECK(illum.ambient(i)[c] == Approx(ambient[c]).epsilon(1e-6));
            CHECK(illum.diffuse(i, Nf)[c] == Approx(diffuse[c]).epsilon(1e-5));
            CHECK(illum.specular(i, Nf, V, roughness)[c] == Approx(specular[c]).epsilon(1e-5));
        }
    }
}

TEST_CASE("Illuminance of an empty batch or without lights gives nothing") {
    PatternLight four(4, 1.0f, false);
    LightList none, lights;
    lights.lights = {&four};
    Diagnostics quiet;
    TextureService textures(quiet);
    ShadingBatch empty;
    Illuminance nothing(empty, ShadingContext{lights, textures});
    Vec3 P(0.0f);
    ShadingBatch one;
    one.size = 1;
    one.P = &P;
    Illuminance dark(one, ShadingContext{none, textures});
    const Vec3 N(0.0f, 0.0f, -1.0f);
    CHECK(dark.ambient(0) == Color(0.0f));
    CHECK(dark.diffuse(0, N) == Color(0.0f));
    CHECK(dark.specular(0, N, N, 0.1f) == Color(0.0f));
}
