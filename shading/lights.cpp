// The RI 3.2 standard lights: ambientlight, distantlight, pointlight, spotlight.
#include <algorithm>

#include "shading/light.h"
#include "shading/texture.h"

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
        : color_(c),
          from_(from),
          axis_(glm::normalize(axis)),
          cosOuter_(std::cos(cone)),
          cosInner_(std::cos(cone - delta)),
          beam_(beam) {}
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

static std::shared_ptr<LightShader> makePlainLight(const std::string &name, const ParamList &p,
                                                   const Mat4 &cameraFromLight);

namespace {

// A light seen through shadow maps: the inner light's Cl times the unoccluded fraction.
class ShadowedLight : public LightShader {
  public:
    ShadowedLight(std::shared_ptr<LightShader> inner, std::vector<std::string> maps,
                  ShadowLookup lookup, const Mat4 &worldFromCamera, Vec3 lightWorld,
                  SourceLocation where, std::vector<std::shared_ptr<const ShadowMap>> preset = {})
        : inner_(std::move(inner)),
          maps_(std::move(maps)),
          lookup_(lookup),
          worldFromCamera_(worldFromCamera),
          lightWorld_(lightWorld),
          where_(std::move(where)),
          preset_(std::move(preset)) {}
    void illuminate(int n, const Vec3 *P, Vec3 *L, Color *Cl,
                    const TextureService &textures) const override {
        inner_->illuminate(n, P, L, Cl, textures);
        auto t0 = LookupCounter::Clock::now();
        std::vector<std::shared_ptr<const ShadowMap>> maps = preset_;
        for (const std::string &m : maps_)
            maps.push_back(m.empty() ? nullptr : textures.shadowMap(m, where_));
        if (maps.empty()) return;
        uint64_t lookups = 0;
        for (int i = 0; i < n; ++i) {
            if (Cl[i] == Color(0.0f)) continue;
            Vec3 Pw = transformPoint(worldFromCamera_, P[i]);
            const ShadowMap *map = maps[0].get();
            if (maps.size() == 6) {
                // shadowpoint: the map of the cube face the point lies behind (px nx py ny pz nz).
                Vec3 d = Pw - lightWorld_;
                int axis = std::abs(d.x) > std::abs(d.y) ? (std::abs(d.x) > std::abs(d.z) ? 0 : 2)
                                                         : (std::abs(d.y) > std::abs(d.z) ? 1 : 2);
                map = maps[2 * axis + (d[axis] < 0 ? 1 : 0)].get();
            }
            if (map) Cl[i] *= 1 - map->occlusion(Pw, lookup_);
            lookups += map != nullptr;
        }
        counter_.add(lookups, t0, LookupCounter::Clock::now());
    }
    LightCounters counters() const override { return counter_.value(); }

  private:
    std::shared_ptr<LightShader> inner_;
    std::vector<std::string> maps_;
    ShadowLookup lookup_;
    Mat4 worldFromCamera_;
    Vec3 lightWorld_;
    SourceLocation where_;
    // Maps the renderer made, instead of named files.
    std::vector<std::shared_ptr<const ShadowMap>> preset_;
    LookupCounter counter_;
};

ShadowLookup lookupParams(const ParamList &p) {
    ShadowLookup lookup;
    lookup.samples = int(p.getFloat("samples", float(lookup.samples)));
    lookup.blur = p.getFloat("blur", lookup.blur);
    lookup.bias = p.getFloat("bias", lookup.bias);
    lookup.width = p.getFloat("width", lookup.width);
    return lookup;
}

}  // namespace

std::shared_ptr<LightShader> makeMappedLight(const std::string &name, const ParamList &p,
                                             const Mat4 &cameraFromLight,
                                             const Mat4 &worldFromCamera,
                                             std::vector<std::shared_ptr<const ShadowMap>> maps) {
    Vec3 from =
        transformPoint(worldFromCamera * cameraFromLight, pointParam(p, "from", Vec3(0, 0, 0)));
    auto plain = makePlainLight(name, p, cameraFromLight);
    if (!plain) return nullptr;
    return std::make_shared<ShadowedLight>(plain, std::vector<std::string>{}, lookupParams(p),
                                           worldFromCamera, from, SourceLocation{},
                                           std::move(maps));
}

std::shared_ptr<LightShader> makeLightShader(const std::string &fullName, const ParamList &p,
                                             const Mat4 &cameraFromLight,
                                             const Mat4 &worldFromCamera,
                                             const SourceLocation &where) {
    // The shadowed lights are the plain ones seen through their maps.
    bool shadowed = fullName.rfind("shadow", 0) == 0 && fullName != "shadow";
    std::string name = shadowed ? fullName.substr(6) : fullName;
    if (shadowed && name != "spot" && name != "distant" && name != "point") return nullptr;
    if (shadowed) name += "light";
    std::shared_ptr<LightShader> plain = makePlainLight(name, p, cameraFromLight);
    if (shadowed && plain) {
        ShadowLookup lookup = lookupParams(p);
        std::vector<std::string> maps;
        if (name == "pointlight") {
            for (const char *face : {"sfpx", "sfnx", "sfpy", "sfny", "sfpz", "sfnz"})
                maps.push_back(p.getString(face, ""));
        } else {
            maps.push_back(p.getString("shadowname", ""));
        }
        Vec3 from =
            transformPoint(worldFromCamera * cameraFromLight, pointParam(p, "from", Vec3(0, 0, 0)));
        return std::make_shared<ShadowedLight>(plain, maps, lookup, worldFromCamera, from, where);
    }
    return plain;
}

static std::shared_ptr<LightShader> makePlainLight(const std::string &name, const ParamList &p,
                                                   const Mat4 &cameraFromLight) {
    Color c = p.getFloat("intensity", 1.0f) * lightColor(p);
    if (name == "ambientlight") return std::make_shared<AmbientLight>(c);
    Vec3 from = transformPoint(cameraFromLight, pointParam(p, "from", Vec3(0, 0, 0)));
    Vec3 to = transformPoint(cameraFromLight, pointParam(p, "to", Vec3(0, 0, 1)));
    if (name == "distantlight") return std::make_shared<DistantLight>(c, from - to);
    if (name == "pointlight") return std::make_shared<PointLight>(c, from);
    if (name == "spotlight") {
        return std::make_shared<SpotLight>(c, from, to - from, p.getFloat("coneangle", radians(30)),
                                           p.getFloat("conedeltaangle", radians(5)),
                                           p.getFloat("beamdistribution", 2));
    }
    return nullptr;
}

}  // namespace penumbra
