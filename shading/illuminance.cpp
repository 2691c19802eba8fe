#include "shading/illuminance.h"

#include <algorithm>

namespace penumbra {

Illuminance::Illuminance(const ShadingBatch &batch, const ShadingContext &ctx)
    : size_(batch.size), convention_(ctx.specular), ambient_(batch.size, Color(0.0f)) {
    // Room for every non-ambient light's samples, and past them for the largest ambient one's.
    const size_t n = size_t(size_);
    int lights = 0, ambientSamples = 0;
    for (const LightShader *light : ctx.lights.lights) {
        const int samples = std::max(1, light->sampleCount(batch));
        if (light->isAmbient())
            ambientSamples = std::max(ambientSamples, samples);
        else
            lights += samples;
    }
    L_.resize(n * size_t(lights + ambientSamples));
    Cl_.resize(L_.size());
    size_t at = 0;  // where the next light's samples go
    for (const LightShader *light : ctx.lights.lights) {
        const int samples = std::max(1, light->sampleCount(batch));
        if (light->isAmbient()) {
            Color *Cl = Cl_.data() + n * size_t(lights);
            light->illuminate(batch, ctx, L_.data() + n * size_t(lights), Cl);
            for (size_t k = 0; k < n * size_t(samples); ++k) ambient_[k % n] += Cl[k];
            continue;
        }
        // Each sample of an area light is a light of its own to the lighting functions. Keep
        // normalised directions: every lighting function wants them.
        light->illuminate(batch, ctx, L_.data() + at, Cl_.data() + at);
        for (size_t i = at; i < at + n * size_t(samples); ++i) L_[i] = safeNormalize(L_[i]);
        at += n * size_t(samples);
    }
    L_.resize(n * size_t(lights));  // (the ambient lights' room is not needed after this)
    Cl_.resize(L_.size());
}

Color Illuminance::diffuse(int i, const Vec3 &Nf) const {
    Color sum(0.0f);
    for (size_t k = size_t(i); k < L_.size(); k += size_t(size_)) {
        float c = glm::dot(L_[k], Nf);
        if (c > 0) sum += Cl_[k] * c;
    }
    return sum;
}

Color Illuminance::specular(int i, const Vec3 &Nf, const Vec3 &V, float roughness) const {
    Color sum(0.0f);
    float n = lobeExponent(roughness, convention_);
    for (size_t k = size_t(i); k < L_.size(); k += size_t(size_)) {
        const Vec3 &Ln = L_[k];
        if (glm::dot(Ln, Nf) <= 0) continue;  // illuminance cone of PI/2 about N
        sum += Cl_[k] * specularLobe(Ln, Nf, V, n);
    }
    return sum;
}

}  // namespace penumbra
