// The RI 3.2 standard lights: ambientlight, distantlight, pointlight, spotlight.
#include <algorithm>

#include "shading/light.h"

namespace penumbra {

namespace {

Color lightColor(const ParamList &p) {
    std::vector<float> c = p.getFloats("lightcolor");
    return c.size() >= 3 ? Color(c[0], c[1], c[2]) : Color(1.0f);
}
Vec3 pointParam(const ParamList &p, const char *name, Vec3 fallback) {
    std::vector<float> v = p.getFloats(name);
    return v.size() >= 3 ? Vec3(v[0], v[1], v[2]) : fallback;
}

class AmbientLight : public LightShader {
public:
    explicit AmbientLight(Color c) : color_(c) {}
    bool isAmbient() const override { return true; }
    void illuminate(int n, const Vec3 *, Vec3 *L, Color *Cl,
                    const TextureService &) const override {
        std::fill(L, L + n, Vec3(0.0f));
        std::fill(Cl, Cl + n, color_);
    }

private:
    Color color_;
};

class DistantLight : public LightShader {
public:
    DistantLight(Color c, Vec3 toLight) : color_(c), toLight_(toLight) {}
    void illuminate(int n, const Vec3 *, Vec3 *L, Color *Cl,
                    const TextureService &) const override {
        std::fill(L, L + n, toLight_);
        std::fill(Cl, Cl + n, color_);
    }

private:
    Color color_;
    Vec3 toLight_;
};

class PointLight : public LightShader {
public:
    PointLight(Color c, Vec3 from) : color_(c), from_(from) {}
    void illuminate(int n, const Vec3 *P, Vec3 *L, Color *Cl,
                    const TextureService &) const override {
        for (int i = 0; i < n; ++i) {
            L[i] = from_ - P[i];
            float d2 = std::max(glm::dot(L[i], L[i]), 1e-20f);
            Cl[i] = color_ / d2;
        }
    }

private:
    Color color_;
    Vec3 from_;
};

float smoothstep(float a, float b, float x) {
    if (x <= a) return 0;
    if (x >= b) return 1;
    float t = (x - a) / (b - a);
    return t * t * (3 - 2 * t);
}

class SpotLight : public LightShader {
public:
    SpotLight(Color c, Vec3 from, Vec3 axis, float cone, float delta, float beam)
        : color_(c), from_(from), axis_(glm::normalize(axis)), cosOuter_(std::cos(cone)),
          cosInner_(std::cos(cone - delta)), beam_(beam) {}
    void illuminate(int n, const Vec3 *P, Vec3 *L, Color *Cl,
                    const TextureService &) const override {
        for (int i = 0; i < n; ++i) {
            L[i] = from_ - P[i];
            float d2 = std::max(glm::dot(L[i], L[i]), 1e-20f);
            float cosangle = glm::dot(-L[i], axis_) / std::sqrt(d2);
            if (cosangle < cosOuter_) {
                Cl[i] = Color(0.0f);
                continue;
            }
            float atten = std::pow(cosangle, beam_) / d2;
            atten *= smoothstep(cosOuter_, cosInner_, cosangle);
            Cl[i] = color_ * atten;
        }
    }

private:
    Color color_;
    Vec3 from_, axis_;
    float cosOuter_, cosInner_, beam_;
};

}  // namespace

std::shared_ptr<LightShader> makeLightShader(const std::string &name, const ParamList &p,
                                             const Mat4 &cameraFromLight) {
    Color c = p.getFloat("intensity", 1.0f) * lightColor(p);
    if (name == "ambientlight") return std::make_shared<AmbientLight>(c);
    Vec3 from = transformPoint(cameraFromLight, pointParam(p, "from", Vec3(0, 0, 0)));
    Vec3 to = transformPoint(cameraFromLight, pointParam(p, "to", Vec3(0, 0, 1)));
    if (name == "distantlight") return std::make_shared<DistantLight>(c, from - to);
    if (name == "pointlight") return std::make_shared<PointLight>(c, from);
    if (name == "spotlight") {
        return std::make_shared<SpotLight>(c, from, to - from,
                                           p.getFloat("coneangle", radians(30)),
                                           p.getFloat("conedeltaangle", radians(5)),
                                           p.getFloat("beamdistribution", 2));
    }
    return nullptr;
}

}  // namespace penumbra
