// Bilinear and bicubic patches; PatchMesh and polygons are cut into these at creation.
#include <xsimd/xsimd.hpp>

#include "renderer/geometry/shape.h"
#include "renderer/scene/attributes.h"
#include "renderer/util/random.h"

namespace penumbra {

namespace {

class BilinearPatch : public Shape {
  public:
    explicit BilinearPatch(const Vec3 c[4]) : c_{c[0], c[1], c[2], c[3]} {}
    bool isPlanar() const override {
        Vec3 n = glm::cross(c_[1] - c_[0], c_[2] - c_[0]);
        float l = glm::length(n);
        if (l == 0) return true;
        float d = std::abs(glm::dot(c_[3] - c_[0], n / l));
        return d <= 1e-6f * glm::length(c_[3] - c_[0]);
    }
    uint64_t fingerprint() const override { return hashFloats(&c_[0].x, 12, 0xb1); }
    void evaluate(int n, const Vec2 *uv, Vec3 *P, Vec3 *dPdu, Vec3 *dPdv) const override {
        for (int i = 0; i < n; ++i) {
            float u = uv[i].x, v = uv[i].y;
            Vec3 bottom = lerp(c_[0], c_[1], u), top = lerp(c_[2], c_[3], u);
            P[i] = lerp(bottom, top, v);
            if (dPdu) dPdu[i] = lerp(c_[1] - c_[0], c_[3] - c_[2], v);
            if (dPdv) dPdv[i] = top - bottom;
        }
    }

  private:
    Vec3 c_[4];
};

class BicubicPatch : public Shape {
  public:
    BicubicPatch(const Vec3 p[16], const Basis &ub, const Basis &vb) : ub_(ub), vb_(vb) {
        for (int i = 0; i < 16; ++i) p_[i] = p[i];
    }
    uint64_t fingerprint() const override {
        return hashFloats(ub_.m, 16, hashFloats(vb_.m, 16, hashFloats(&p_[0].x, 48, 0xb3)));
    }
    void evaluate(int n, const Vec2 *uv, Vec3 *P, Vec3 *dPdu, Vec3 *dPdv) const override {
        // Positions alone skip the derivatives' sums (the positions' are the same either way).
        if (dPdu || dPdv)
            evaluateAll<true>(n, uv, P, dPdu, dPdv);
        else
            evaluateAll<false>(n, uv, P, dPdu, dPdv);
    }
    void interpolateVertex(const Primvar &var, int n, const Vec2 *uv, float *out) const override {
        int comps = var.decl.components();
        if (var.data.size() != size_t(16 * comps)) return Shape::interpolateVertex(var, n, uv, out);
        for (int i = 0; i < n; ++i) {
            float wu[4], dwu[4], wv[4], dwv[4];
            ub_.weights(uv[i].x, wu, dwu);
            vb_.weights(uv[i].y, wv, dwv);
            for (int c = 0; c < comps; ++c) {
                float s = 0;
                for (int j = 0; j < 4; ++j)
                    for (int k = 0; k < 4; ++k)
                        s += wv[j] * wu[k] * var.data[(j * 4 + k) * comps + c];
                out[i * comps + c] = s;
            }
        }
    }

  private:
    using FloatBatch = xsimd::batch<float>;
    template <bool Derivs>
    void evaluateAll(int n, const Vec2 *uv, Vec3 *P, Vec3 *dPdu, Vec3 *dPdv) const {
        // Points a batch at a time, then the rest one by one: the same products and sums in
        // the same order per lane, so a point does not depend on its batch.
        constexpr int L = FloatBatch::size;
        int i = 0;
        for (; i + L <= n; i += L) {
            alignas(xsimd::default_arch::alignment()) float u[L], v[L];
            for (int l = 0; l < L; ++l) u[l] = uv[i + l].x, v[l] = uv[i + l].y;
            alignas(xsimd::default_arch::alignment()) float out[9][L];
            evaluateAt<Derivs>(FloatBatch::load_aligned(u), FloatBatch::load_aligned(v), out);
            for (int l = 0; l < L; ++l) {
                P[i + l] = Vec3(out[0][l], out[1][l], out[2][l]);
                if (dPdu) dPdu[i + l] = Vec3(out[3][l], out[4][l], out[5][l]);
                if (dPdv) dPdv[i + l] = Vec3(out[6][l], out[7][l], out[8][l]);
            }
        }
        for (; i < n; ++i) {
            float out[9][1];
            evaluateAt<Derivs>(uv[i].x, uv[i].y, out);
            P[i] = Vec3(out[0][0], out[1][0], out[2][0]);
            if (dPdu) dPdu[i] = Vec3(out[3][0], out[4][0], out[5][0]);
            if (dPdv) dPdv[i] = Vec3(out[6][0], out[7][0], out[8][0]);
        }
    }
    // P, dP/du and dP/dv at (u, v), component by component (F: float or a batch of floats).
    template <bool Derivs, typename F, int L>
    void evaluateAt(F u, F v, float (&out)[9][L]) const {
        F wu[4], dwu[4], wv[4], dwv[4];
        ub_.weights(u, wu, dwu);
        vb_.weights(v, wv, dwv);
        F p[3] = {F(0.0f), F(0.0f), F(0.0f)}, du[3] = {p[0], p[0], p[0]},
          dv[3] = {p[0], p[0], p[0]};
        for (int j = 0; j < 4; ++j)
            for (int k = 0; k < 4; ++k) {
                const Vec3 &c = p_[j * 4 + k];
                const F a = wv[j] * wu[k];
                for (int x = 0; x < 3; ++x) p[x] += a * c[x];
                if (!Derivs) continue;
                const F b = wv[j] * dwu[k], d = dwv[j] * wu[k];
                for (int x = 0; x < 3; ++x) {
                    du[x] += b * c[x];
                    dv[x] += d * c[x];
                }
            }
        for (int x = 0; x < 3; ++x) {
            store(p[x], out[x]);
            if (!Derivs) continue;
            store(du[x], out[3 + x]);
            store(dv[x], out[6 + x]);
        }
    }
    static void store(float f, float (&out)[1]) { out[0] = f; }
    template <int L>
    static void store(FloatBatch f, float (&out)[L]) {
        f.store_aligned(out);
    }

    Vec3 p_[16];
    Basis ub_, vb_;
};

}  // namespace

std::shared_ptr<Shape> makeBilinearPatch(const Vec3 corners[4]) {
    return std::make_shared<BilinearPatch>(corners);
}

std::shared_ptr<Shape> makeBicubicPatch(const Vec3 points[16], const Basis &uBasis,
                                        const Basis &vBasis) {
    return std::make_shared<BicubicPatch>(points, uBasis, vBasis);
}

}  // namespace penumbra
