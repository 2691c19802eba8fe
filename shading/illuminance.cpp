#include "shading/illuminance.h"

namespace penumbra {

Illuminance::Illuminance(const ShadingBatch &batch, const LightList &lights,
                         const TextureService &textures)
    : size_(batch.size), ambient_(batch.size, Color(0.0f)) {
    std::vector<Vec3> L(batch.size);
    std::vector<Color> Cl(batch.size);
    for (const LightShader *light : lights.lights) {
        light->illuminate(batch.size, batch.P, L.data(), Cl.data(), textures);
        if (light->isAmbient()) {
            for (int i = 0; i < size_; ++i) ambient_[i] += Cl[i];
        } else {
            // Keep normalised directions: every lighting function wants them.
            for (Vec3 &l : L) l = safeNormalize(l);
            L_.push_back(L);
            Cl_.push_back(Cl);
        }
    }
}

Color Illuminance::diffuse(int i, const Vec3 &Nf) const {
    Color sum(0.0f);
    for (size_t l = 0; l < L_.size(); ++l) {
        float c = glm::dot(L_[l][i], Nf);
        if (c > 0) sum += Cl_[l][i] * c;
    }
    return sum;
}

Color Illuminance::specular(int i, const Vec3 &Nf, const Vec3 &V, float roughness) const {
    Color sum(0.0f);
    for (size_t l = 0; l < L_.size(); ++l) {
        const Vec3 &Ln = L_[l][i];
        if (glm::dot(Ln, Nf) <= 0) continue;  // illuminance cone of PI/2 about N
        sum += Cl_[l][i] * specularLobe(Ln, Nf, V, roughness);
    }
    return sum;
}

}  // namespace penumbra
