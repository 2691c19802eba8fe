// The RenderMan shading-language lighting functions over a batch: ambient, diffuse, specular.
#pragma once

#include <vector>

#include "shading/batch.h"
#include "shading/context.h"
#include "shading/specular.h"

namespace penumbra {

// Per-batch light evaluation, computed once and shared by the lighting functions.
class Illuminance {
  public:
    Illuminance(const ShadingBatch &batch, const ShadingContext &ctx);
    Color ambient(int i) const { return ambient_[i]; }
    // Sum of Cl * max(0, Ln . Nf) over non-ambient lights.
    Color diffuse(int i, const Vec3 &Nf) const;
    // Sum of Cl * specularLobe over non-ambient lights, the lobe's exponent from roughness by
    // the frame's convention.
    Color specular(int i, const Vec3 &Nf, const Vec3 &V, float roughness) const;

  private:
    int size_;
    SpecularConvention convention_;
    std::vector<Color> ambient_;
    // Light l's direction (normalised) and colour at point i: [l * size_ + i], each sample of a
    // non-ambient light a light of its own. One array each, not one per light: a grid's shading
    // allocates three arrays, whatever its lights.
    std::vector<Vec3> L_;
    std::vector<Color> Cl_;
};

inline Vec3 faceforward(const Vec3 &N, const Vec3 &I) { return glm::dot(N, I) > 0 ? -N : N; }

inline Vec3 safeNormalize(const Vec3 &v) {
    float l = glm::length(v);
    return l > 0 ? v / l : Vec3(0, 0, 1);
}

}  // namespace penumbra
