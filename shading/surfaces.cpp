// The RI 3.2 Appendix A surfaces, over batches of shading points.
#include <map>

#include <cstring>

#include "renderer/util/random.h"
#include "shading/illuminance.h"
#include "shading/sampling.h"
#include "shading/surface.h"
#include "shading/texture.h"

namespace penumbra {

namespace {

Color colorParam(const ParamList &p, const char *name, Color fallback) {
    std::vector<float> v = p.getFloats(name);
    return v.size() >= 3 ? Color(v[0], v[1], v[2]) : fallback;
}

// Nf = faceforward(normalize(N), I) and V = -normalize(I), the inputs every lit surface wants.
struct View {
    Vec3 Nf, V;
    View(const ShadingBatch &b, int i) {
        Vec3 In = safeNormalize(b.I[i]);
        Nf = faceforward(safeNormalize(b.N[i]), In);
        V = -In;
    }
};

class ConstantSurface : public SurfaceShader {
  public:
    void shade(ShadingBatch &b, const LightList &, const TextureService &) const override {
        for (int i = 0; i < b.size; ++i) {
            b.Oi[i] = b.Os[i];
            b.Ci[i] = b.Os[i] * b.Cs[i];
        }
    }
};

// "null": writes nothing visible but stays opaque, so depth passes see the geometry.
class NullSurface : public SurfaceShader {
  public:
    void shade(ShadingBatch &b, const LightList &, const TextureService &) const override {
        for (int i = 0; i < b.size; ++i) {
            b.Oi[i] = b.Os[i];
            b.Ci[i] = Color(0.0f);
        }
    }
};

class DefaultSurface : public SurfaceShader {
  public:
    explicit DefaultSurface(const ParamList &p)
        : Ka_(p.getFloat("Ka", 0.2f)), Kd_(p.getFloat("Kd", 0.8f)) {}
    void shade(ShadingBatch &b, const LightList &, const TextureService &) const override {
        for (int i = 0; i < b.size; ++i) {
            float d = glm::dot(safeNormalize(b.I[i]), safeNormalize(b.N[i]));
            b.Oi[i] = b.Os[i];
            b.Ci[i] = b.Os[i] * b.Cs[i] * (Ka_ + Kd_ * d * d);
        }
    }

  private:
    float Ka_, Kd_;
};

class MatteSurface : public SurfaceShader {
  public:
    explicit MatteSurface(const ParamList &p)
        : Ka_(p.getFloat("Ka", 1)), Kd_(p.getFloat("Kd", 1)) {}
    void shade(ShadingBatch &b, const LightList &lights,
               const TextureService &textures) const override {
        Illuminance illum(b, lights, textures);
        FloatInput Ka = bindFloat(b, "Ka", Ka_), Kd = bindFloat(b, "Kd", Kd_);
        for (int i = 0; i < b.size; ++i) {
            View view(b, i);
            b.Oi[i] = b.Os[i];
            b.Ci[i] =
                b.Os[i] * b.Cs[i] * (Ka[i] * illum.ambient(i) + Kd[i] * illum.diffuse(i, view.Nf));
        }
    }

  private:
    float Ka_, Kd_;
};

class MetalSurface : public SurfaceShader {
  public:
    MetalSurface(const ParamList &p, bool shiny)
        : Ka_(p.getFloat("Ka", 1)),
          Ks_(p.getFloat("Ks", 1)),
          Kr_(p.getFloat("Kr", 1)),
          roughness_(p.getFloat("roughness", 0.1f)),
          texturename_(shiny ? p.getString("texturename", "") : "") {}
    void shade(ShadingBatch &b, const LightList &lights,
               const TextureService &textures) const override {
        Illuminance illum(b, lights, textures);
        for (int i = 0; i < b.size; ++i) {
            View view(b, i);
            Color c = Ka_ * illum.ambient(i) + Ks_ * illum.specular(i, view.Nf, view.V, roughness_);
            if (!texturename_.empty()) {
                Vec3 R = glm::reflect(-view.V, view.Nf);
                Vec3 Rw = glm::normalize(transformVector(b.worldFromCamera, R));
                float env[3] = {0, 0, 0};
                if (textures.environment(texturename_, Rw, Vec3(0.0f), Vec3(0.0f), 3, env))
                    c += Kr_ * Color(env[0], env[1], env[2]);
            }
            b.Oi[i] = b.Os[i];
            b.Ci[i] = b.Os[i] * b.Cs[i] * c;
        }
    }

  private:
    float Ka_, Ks_, Kr_, roughness_;
    std::string texturename_;
};

class PlasticSurface : public SurfaceShader {
  public:
    PlasticSurface(const ParamList &p, bool painted)
        : Ka_(p.getFloat("Ka", 1)),
          Kd_(p.getFloat("Kd", 0.5f)),
          Ks_(p.getFloat("Ks", 0.5f)),
          roughness_(p.getFloat("roughness", 0.1f)),
          specularcolor_(colorParam(p, "specularcolor", Color(1.0f))),
          texturename_(painted ? p.getString("texturename", "") : "") {}
    void shade(ShadingBatch &b, const LightList &lights,
               const TextureService &textures) const override {
        Illuminance illum(b, lights, textures);
        FloatInput Ka = bindFloat(b, "Ka", Ka_), Kd = bindFloat(b, "Kd", Kd_),
                   Ks = bindFloat(b, "Ks", Ks_), roughness = bindFloat(b, "roughness", roughness_);
        ColorInput specularcolor = bindColor(b, "specularcolor", specularcolor_);
        for (int i = 0; i < b.size; ++i) {
            View view(b, i);
            Color Ct = b.Cs[i];
            if (!texturename_.empty()) {
                float tex[3] = {1, 1, 1};
                if (textures.texture(texturename_, b.s[i], b.t[i], b.dsdx[i], b.dtdx[i], b.dsdy[i],
                                     b.dtdy[i], 3, tex))
                    Ct *= Color(tex[0], tex[1], tex[2]);
            }
            b.Oi[i] = b.Os[i];
            b.Ci[i] = b.Os[i] *
                      (Ct * (Ka[i] * illum.ambient(i) + Kd[i] * illum.diffuse(i, view.Nf)) +
                       specularcolor[i] * Ks[i] * illum.specular(i, view.Nf, view.V, roughness[i]));
        }
    }

  private:
    float Ka_, Kd_, Ks_, roughness_;
    Color specularcolor_;
    std::string texturename_;
};

// Stratified half vectors of the lobe cos(N,H)^n about Nf, k x k of them, jittered from a hash
// of the point so the answer is the same on every run and thread: calls f(H) for each.
template <typename F>
void forLobeHalfVectors(const Vec3 &P, const Vec3 &Nf, float n, int k, uint64_t salt, F &&f) {
    Vec3 t, bt;
    frameAround(Nf, &t, &bt);
    uint32_t bits[3];
    std::memcpy(bits, &P, sizeof bits);
    Rng rng(hashValues(bits[0], bits[1], bits[2], salt));
    for (int sj = 0; sj < k; ++sj)
        for (int si = 0; si < k; ++si) {
            Vec3 h = sampleLobeHalfVector((si + rng.uniform()) / k, (sj + rng.uniform()) / k, n);
            f(h.x * t + h.y * bt + h.z * Nf);
        }
}

// The mirror of the view about H, folded back above the surface when the lobe dips below it.
inline Vec3 lobeReflection(const View &view, const Vec3 &H) {
    Vec3 R = glm::reflect(-view.V, H);
    if (glm::dot(R, view.Nf) < 0) R -= 2 * glm::dot(R, view.Nf) * view.Nf;
    return R;
}

// An environment lookup of a unit world direction, filtered over an angle `width` (radians).
inline Color environmentLookupWorld(const TextureService &textures, const std::string &name,
                                    const Vec3 &w, float width) {
    Vec3 u, v;
    frameAround(w, &u, &v);
    float env[3] = {0, 0, 0};
    textures.environment(name, w, u * width, v * width, 3, env);
    return Color(env[0], env[1], env[2]);
}

// The same for a camera-space direction.
inline Color environmentLookup(const TextureService &textures, const std::string &name,
                               const ShadingBatch &b, const Vec3 &dir, float width) {
    return environmentLookupWorld(textures, name,
                                  glm::normalize(transformVector(b.worldFromCamera, dir)), width);
}

// Reflections through a parallax map (a flat reflector's map from the mirrored eye, with the
// distance to what it saw): the ray from P along R is marched through the distances to the
// first point at or behind what the map saw, and the lookup is aimed from the map's eye at that
// point, blurred by the lobe's share times the distance from P. So a reflection is sharp where
// the reflected object touches the reflector and blurs with its height above it (figure 7).
struct ParallaxReflection {
    const DistanceMap &map;
    Vec3 e;  // P from the map's eye
    float scale;
    ParallaxReflection(const MadeEnvironment &m, const Vec3 &Pworld)
        : map(*m.distance), e(Pworld - m.from), scale(glm::length(e)) {}
    // The distance along R to what the ray meets, or a negative value when it meets nothing.
    float hit(const Vec3 &R) const {
        constexpr int steps = 16;
        float reach = 4 * scale, prev = 0;
        for (int i = 1; i <= steps; ++i) {
            // Finer steps near P, where contact shadows and contact reflections are.
            float f = float(i) / steps, t = reach * f * f;
            Vec3 x = e + t * R;
            float over = glm::length(x) - map.at(x);
            if (over >= 0 && over <= 2 * (t - prev) + 1e-3f * scale) {
                float lo = prev, hi = t;
                for (int k = 0; k < 5; ++k) {
                    float mid = 0.5f * (lo + hi);
                    Vec3 y = e + mid * R;
                    (glm::length(y) >= map.at(y) ? hi : lo) = mid;
                }
                return hi;
            }
            prev = t;
        }
        return -1;
    }
    Color lookup(const TextureService &textures, const std::string &name, const Vec3 &R,
                 float width) const {
        float t = hit(R);
        if (t < 0) return environmentLookupWorld(textures, name, R, width);  // the distance
        Vec3 aim = e + t * R;
        float l = glm::length(aim);
        if (!(l > 0)) return Color(0.0f);
        return environmentLookupWorld(textures, name, aim / l, width * t / l);
    }
};

// Gloss (the paper's 2.1): reflection directions sampled over the same lobe that makes the
// highlight, each environment lookup filtered to its share of the lobe; their plain average is
// the reflection, so a uniform environment comes back unchanged at every roughness.
class GlossySurface : public SurfaceShader {
  public:
    explicit GlossySurface(const ParamList &p)
        : Ka_(p.getFloat("Ka", 1)),
          Kd_(p.getFloat("Kd", 0.5f)),
          Ks_(p.getFloat("Ks", 0.5f)),
          Kr_(p.getFloat("Kr", 1)),
          roughness_(p.getFloat("roughness", 0.1f)),
          samples_(std::max(1, int(p.getFloat("samples", 16)))),
          envname_(p.getString("envname", p.getString("texturename", ""))) {}
    void shade(ShadingBatch &b, const LightList &lights,
               const TextureService &textures) const override {
        Illuminance illum(b, lights, textures);
        float n = lobeExponent(roughness_);
        int k = std::max(1, int(std::lround(std::sqrt(float(samples_)))));
        // Each sample covers about 1/k of the lobe's width in each direction.
        float share = 2 * lobeHalfWidth(n) / k;
        const MadeEnvironment *parallax =
            envname_.empty() ? nullptr : textures.parallaxMap(envname_);
        for (int i = 0; i < b.size; ++i) {
            View view(b, i);
            Color c = b.Cs[i] * (Ka_ * illum.ambient(i) + Kd_ * illum.diffuse(i, view.Nf)) +
                      Ks_ * illum.specular(i, view.Nf, view.V, roughness_);
            if (!envname_.empty() && Kr_ != 0) {
                Color sum(0.0f);
                if (parallax) {
                    ParallaxReflection r(*parallax, transformPoint(b.worldFromCamera, b.P[i]));
                    forLobeHalfVectors(b.P[i], view.Nf, n, k, 17, [&](const Vec3 &H) {
                        Vec3 R = transformVector(b.worldFromCamera, lobeReflection(view, H));
                        sum += r.lookup(textures, envname_, glm::normalize(R), share);
                    });
                } else {
                    forLobeHalfVectors(b.P[i], view.Nf, n, k, 17, [&](const Vec3 &H) {
                        sum += environmentLookup(textures, envname_, b, lobeReflection(view, H),
                                                 share);
                    });
                }
                c += Kr_ * sum / float(k * k);
            }
            b.Oi[i] = b.Os[i];
            b.Ci[i] = b.Os[i] * c;
        }
    }

  private:
    float Ka_, Kd_, Ks_, Kr_, roughness_;
    int samples_;
    std::string envname_;
};

// Translucency (the paper's 2.2): transmitted directions refracted through half vectors of the
// same lobe, averaged; at roughness 0 the lobe collapses and the transmission is sharp. Without
// ray tracing what is seen through the surface is the environment map.
class GlassSurface : public SurfaceShader {
  public:
    explicit GlassSurface(const ParamList &p)
        : Kr_(p.getFloat("Kr", 0.1f)),
          Kt_(p.getFloat("Kt", 0.9f)),
          ior_(p.getFloat("ior", p.getFloat("eta", 1.5f))),
          roughness_(p.getFloat("roughness", 0)),
          samples_(std::max(1, int(p.getFloat("samples", 16)))),
          envname_(p.getString("envname", p.getString("texturename", ""))) {}
    void shade(ShadingBatch &b, const LightList &, const TextureService &textures) const override {
        float n = lobeExponent(roughness_);
        int k = std::max(1, int(std::lround(std::sqrt(float(samples_)))));
        float share = roughness_ > 0 ? 2 * lobeHalfWidth(n) / k : 0;
        for (int i = 0; i < b.size; ++i) {
            View view(b, i);
            Color c(0.0f);
            if (!envname_.empty()) {
                Color reflected(0.0f), transmitted(0.0f);
                forLobeHalfVectors(b.P[i], view.Nf, n, k, 23, [&](const Vec3 &H) {
                    Vec3 R = lobeReflection(view, H);
                    Vec3 T = glm::refract(-view.V, H, 1 / ior_);
                    Color r = environmentLookup(textures, envname_, b, R, share);
                    reflected += r;
                    // Total internal reflection sends the light back: reflect instead.
                    transmitted +=
                        glm::dot(T, T) > 0 ? environmentLookup(textures, envname_, b, T, share) : r;
                });
                float inv = 1.0f / float(k * k);
                c = Kr_ * reflected * inv + Kt_ * transmitted * inv * b.Cs[i];
            }
            b.Oi[i] = b.Os[i];
            b.Ci[i] = b.Os[i] * c;
        }
    }

  private:
    float Kr_, Kt_, ior_, roughness_;
    int samples_;
    std::string envname_;
};

}  // namespace

bool isBuiltinSurface(const std::string &name) {
    static const char *names[] = {"constant", "matte",          "metal",          "shinymetal",
                                  "plastic",  "paintedplastic", "defaultsurface", "null",
                                  "glossy",   "glass"};
    for (const char *n : names)
        if (name == n) return true;
    return false;
}

std::shared_ptr<SurfaceShader> makeSurfaceShader(const std::string &name, const ParamList &p) {
    if (name == "constant") return std::make_shared<ConstantSurface>();
    if (name == "null") return std::make_shared<NullSurface>();
    if (name == "defaultsurface") return std::make_shared<DefaultSurface>(p);
    if (name == "matte") return std::make_shared<MatteSurface>(p);
    if (name == "metal") return std::make_shared<MetalSurface>(p, false);
    if (name == "shinymetal") return std::make_shared<MetalSurface>(p, true);
    if (name == "plastic") return std::make_shared<PlasticSurface>(p, false);
    if (name == "paintedplastic") return std::make_shared<PlasticSurface>(p, true);
    if (name == "glossy") return std::make_shared<GlossySurface>(p);
    if (name == "glass") return std::make_shared<GlassSurface>(p);
    return nullptr;
}

}  // namespace penumbra
