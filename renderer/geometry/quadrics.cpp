// Sphere, Cylinder, Cone, Disk, Paraboloid, Hyperboloid and Torus with their sweeps (RI 3.2 5.2).
#include <cmath>
#include <cstring>

#include "renderer/geometry/polynomial.h"
#include "renderer/geometry/shape.h"
#include "renderer/util/random.h"

namespace penumbra {

namespace {

class Quadric : public Shape {
  public:
    Quadric(QuadricKind kind, const std::vector<float> &a) : kind_(kind) {
        switch (kind) {
            case QuadricKind::Sphere: {
                r_ = a[0];
                float zmin = std::clamp(a[1], -std::abs(r_), std::abs(r_));
                float zmax = std::clamp(a[2], -std::abs(r_), std::abs(r_));
                phiMin_ = r_ != 0 ? std::asin(zmin / r_) : 0;
                phiMax_ = r_ != 0 ? std::asin(zmax / r_) : 0;
                thetaMax_ = radians(a[3]);
                break;
            }
            case QuadricKind::Cylinder:
                r_ = a[0], zMin_ = a[1], zMax_ = a[2], thetaMax_ = radians(a[3]);
                break;
            case QuadricKind::Cone:
                zMax_ = a[0], r_ = a[1], thetaMax_ = radians(a[2]);
                break;
            case QuadricKind::Disk:
                zMax_ = a[0], r_ = a[1], thetaMax_ = radians(a[2]);
                break;
            case QuadricKind::Paraboloid:
                r_ = a[0], zMin_ = a[1], zMax_ = a[2], thetaMax_ = radians(a[3]);
                break;
            case QuadricKind::Hyperboloid:
                p1_ = Vec3(a[0], a[1], a[2]), p2_ = Vec3(a[3], a[4], a[5]);
                thetaMax_ = radians(a[6]);
                break;
            case QuadricKind::Torus:
                r_ = a[0], rMinor_ = a[1], phiMin_ = radians(a[2]), phiMax_ = radians(a[3]);
                thetaMax_ = radians(a[4]);
                break;
        }
    }

    bool isPlanar() const override { return kind_ == QuadricKind::Disk && thetaMax_ == 0; }

    uint64_t fingerprint() const override {
        float v[14] = {float(kind_), r_,    rMinor_, zMin_, zMax_, phiMin_, phiMax_,
                       thetaMax_,    p1_.x, p1_.y,   p1_.z, p2_.x, p2_.y,   p2_.z};
        return hashFloats(v, 14, 0x51);
    }

    bool intersectsExactly() const override {
        if (thetaMax_ == 0 || !std::isfinite(thetaMax_)) return false;
        switch (kind_) {
            case QuadricKind::Sphere:
                return r_ > 0 && phiMax_ != phiMin_;
            case QuadricKind::Cylinder:
                return r_ > 0 && zMax_ != zMin_;
            case QuadricKind::Cone:
                return r_ > 0 && zMax_ != 0;
            case QuadricKind::Disk:
                return r_ > 0;
            case QuadricKind::Paraboloid:
                return r_ > 0 && zMax_ != 0 && zMax_ != zMin_;
            case QuadricKind::Hyperboloid:
                return p1_.z != p2_.z;
            case QuadricKind::Torus:
                return r_ > 0 && rMinor_ > 0 && phiMax_ != phiMin_;
        }
        return false;
    }

    Bounds3f bound() const override {
        auto box = [](double r, double z0, double z1) {
            Bounds3f b;
            b.extend(Vec3(-r, -r, std::min(z0, z1)));
            b.extend(Vec3(r, r, std::max(z0, z1)));
            return b;
        };
        double r = std::abs(r_);
        switch (kind_) {
            case QuadricKind::Sphere:
                return box(r, r_ * std::sin(phiMin_), r_ * std::sin(phiMax_));
            case QuadricKind::Cylinder:
                return box(r, zMin_, zMax_);
            case QuadricKind::Cone:
                return box(r, 0, zMax_);
            case QuadricKind::Disk:
                return box(r, zMax_, zMax_);
            case QuadricKind::Paraboloid: {
                double zm = std::max(std::abs(zMin_), std::abs(zMax_));
                return box(r * std::sqrt(zm / std::max(std::abs(zMax_), 1e-30f)), zMin_, zMax_);
            }
            case QuadricKind::Hyperboloid:
                return box(std::max(glm::length(Vec2(p1_)), glm::length(Vec2(p2_))), p1_.z, p2_.z);
            case QuadricKind::Torus:
                return box(r + std::abs(rMinor_), -rMinor_, rMinor_);
        }
        return Shape::bound();
    }

    bool intersect(const DVec3 &o, const DVec3 &d, double tmin, double tmax, double *tHit,
                   Vec2 *uvHit) const override {
        // Candidate distances along the ray, nearest first; the first one inside the sweep and
        // the surface's limits is the hit.
        double roots[4];
        int n = candidates(o, d, tmin, tmax, roots);
        for (int i = 0; i < n; ++i) {
            double t = roots[i];
            if (!(t > tmin && t < tmax)) continue;
            DVec3 p = o + t * d;
            Vec2 uv;
            if (!parameters(p, &uv)) continue;
            *tHit = t;
            *uvHit = uv;
            return true;
        }
        return false;
    }

    void evaluate(int n, const Vec2 *uv, Vec3 *P, Vec3 *dPdu, Vec3 *dPdv) const override {
        SinCos aroundMemo, acrossMemo;
        for (int i = 0; i < n; ++i) {
            Vec3 p, du, dv;
            point(uv[i].x, uv[i].y, aroundMemo, acrossMemo, &p, &du, &dv);
            P[i] = p;
            if (dPdu) dPdu[i] = du;
            if (dPdv) dPdv[i] = dv;
        }
    }

  private:
    // The distances where the ray meets the whole (unswept, unclipped) surface, sorted.
    int candidates(const DVec3 &o, const DVec3 &d, double tmin, double tmax, double *t) const {
        double ox = o.x, oy = o.y, oz = o.z, dx = d.x, dy = d.y, dz = d.z;
        double a = 0, b = 0, c = 0;
        switch (kind_) {
            case QuadricKind::Sphere:
                a = glm::dot(d, d), b = 2 * glm::dot(o, d), c = glm::dot(o, o) - double(r_) * r_;
                break;
            case QuadricKind::Cylinder:
                a = dx * dx + dy * dy, b = 2 * (ox * dx + oy * dy);
                c = ox * ox + oy * oy - double(r_) * r_;
                break;
            case QuadricKind::Cone: {
                // x^2 + y^2 = (r - k z)^2 with k = r / height.
                double k = double(r_) / zMax_, A = r_ - k * oz, B = k * dz;
                a = dx * dx + dy * dy - B * B;
                b = 2 * (ox * dx + oy * dy) + 2 * A * B;
                c = ox * ox + oy * oy - A * A;
                break;
            }
            case QuadricKind::Disk:
                if (dz == 0) return 0;
                t[0] = (zMax_ - oz) / dz;
                return 1;
            case QuadricKind::Paraboloid: {
                // x^2 + y^2 = k z with k = rmax^2 / zmax.
                double k = double(r_) * r_ / zMax_;
                a = dx * dx + dy * dy, b = 2 * (ox * dx + oy * dy) - k * dz;
                c = ox * ox + oy * oy - k * oz;
                break;
            }
            case QuadricKind::Hyperboloid: {
                // x^2 + y^2 = |L(v)|^2 for the line L(v) = p1 + v (p2 - p1), v linear in z.
                double dzl = double(p2_.z) - p1_.z;
                double v0 = (oz - p1_.z) / dzl, v1 = dz / dzl;
                DVec3 e = DVec3(p2_ - p1_);
                double aa = double(p1_.x) * p1_.x + double(p1_.y) * p1_.y,
                       ab = double(p1_.x) * e.x + double(p1_.y) * e.y, bb = e.x * e.x + e.y * e.y;
                a = dx * dx + dy * dy - bb * v1 * v1;
                b = 2 * (ox * dx + oy * dy) - 2 * ab * v1 - 2 * bb * v0 * v1;
                c = ox * ox + oy * oy - aa - 2 * ab * v0 - bb * v0 * v0;
                break;
            }
            case QuadricKind::Torus: {
                // (|p|^2 - R^2 - r^2)^2 = 4 R^2 (r^2 - z^2), solved from the ray's point nearest
                // the centre, with a unit direction, so the quartic stays well conditioned.
                double len = glm::length(d);
                DVec3 u = d / len;
                double tc = -glm::dot(o, u);
                DVec3 q = o + tc * u;
                double R2 = double(r_) * r_, r2 = double(rMinor_) * rMinor_;
                double f = glm::dot(q, u), e = glm::dot(q, q) - R2 - r2;
                double coeffs[5] = {e * e - 4 * R2 * (r2 - q.z * q.z),
                                    4 * f * e + 8 * R2 * q.z * u.z,
                                    2 * e + 4 * f * f + 4 * R2 * u.z * u.z, 4 * f, 1};
                double reach = double(r_) + rMinor_;
                double lo = std::max(-reach * 1.01, tmin * len - tc),
                       hi = std::min(reach * 1.01, (tmax < 1e300 ? tmax * len : 1e300) - tc);
                if (!(lo < hi)) return 0;
                int n = polynomialRoots(coeffs, 4, lo, hi, t);
                for (int i = 0; i < n; ++i) t[i] = (t[i] + tc) / len;
                return n;
            }
        }
        return quadraticRoots(a, b, c, t);
    }

    // u of the angle of (x, y) along the sweep (negative sweeps run clockwise), or false when
    // the angle lies outside it.
    bool sweep(double angle, float *u) const {
        double tm = thetaMax_, twoPi = 2 * 3.14159265358979323846;
        double a = std::remainder(angle, twoPi);  // in [-pi, pi]
        if (tm >= 0) {
            if (a < 0) a += twoPi;
            if (a > tm && tm < twoPi) return false;
        } else {
            if (a > 0) a -= twoPi;
            if (a < tm && tm > -twoPi) return false;
        }
        *u = float(std::clamp(a / tm, 0.0, 1.0));
        return true;
    }

    // The (u,v) of a point on the surface, or false when it lies outside the sweep or the
    // surface's limits.
    bool parameters(const DVec3 &p, Vec2 *uv) const {
        auto between = [](double x, double a, double b) {
            return x >= std::min(a, b) && x <= std::max(a, b);
        };
        float u = 0;
        double v = 0;
        switch (kind_) {
            case QuadricKind::Sphere: {
                double zlo = r_ * std::sin(phiMin_), zhi = r_ * std::sin(phiMax_);
                if (!between(p.z, zlo, zhi) || !sweep(std::atan2(p.y, p.x), &u)) return false;
                double phi = std::asin(std::clamp(p.z / r_, -1.0, 1.0));
                v = (phi - phiMin_) / (phiMax_ - phiMin_);
                break;
            }
            case QuadricKind::Cylinder:
                if (!between(p.z, zMin_, zMax_) || !sweep(std::atan2(p.y, p.x), &u)) return false;
                v = (p.z - zMin_) / (zMax_ - zMin_);
                break;
            case QuadricKind::Cone:
                v = p.z / zMax_;
                if (!(v >= 0 && v <= 1) || !sweep(std::atan2(p.y, p.x), &u)) return false;
                break;
            case QuadricKind::Disk: {
                double dist = std::sqrt(p.x * p.x + p.y * p.y);
                if (dist > r_ || !sweep(std::atan2(p.y, p.x), &u)) return false;
                v = 1 - dist / r_;
                break;
            }
            case QuadricKind::Paraboloid:
                if (!between(p.z, zMin_, zMax_) || !sweep(std::atan2(p.y, p.x), &u)) return false;
                v = (p.z - zMin_) / (zMax_ - zMin_);
                break;
            case QuadricKind::Hyperboloid: {
                v = (p.z - p1_.z) / (double(p2_.z) - p1_.z);
                if (!(v >= 0 && v <= 1)) return false;
                DVec3 l = DVec3(p1_) + v * DVec3(p2_ - p1_);
                if (!sweep(std::atan2(p.y, p.x) - std::atan2(l.y, l.x), &u)) return false;
                break;
            }
            case QuadricKind::Torus: {
                if (!sweep(std::atan2(p.y, p.x), &u)) return false;
                double rho = std::sqrt(p.x * p.x + p.y * p.y);
                double phi = std::atan2(p.z, rho - r_), lo = std::min(phiMin_, phiMax_);
                double twoPi = 2 * 3.14159265358979323846;
                phi = lo + std::fmod(std::fmod(phi - lo, twoPi) + twoPi, twoPi);
                if (phi > std::max(phiMin_, phiMax_) + 1e-7) return false;
                v = (phi - phiMin_) / (double(phiMax_) - phiMin_);
                break;
            }
        }
        *uv = Vec2(u, float(std::clamp(v, 0.0, 1.0)));
        return true;
    }

    // cos and sin of angles, remembered by the angle's bits: a grid repeats its u down each
    // column and its v along each row, and the same float always gives the same two values.
    struct SinCos {
        static constexpr int Size = 64;
        uint32_t key[Size];
        bool known[Size] = {};
        float c[Size], s[Size];
        void operator()(float angle, float *cosine, float *sine) {
            uint32_t bits;
            std::memcpy(&bits, &angle, sizeof bits);
            const uint32_t slot = (bits * 2654435761u) >> 26;
            if (!known[slot] || key[slot] != bits) {
                known[slot] = true, key[slot] = bits;
                c[slot] = std::cos(angle), s[slot] = std::sin(angle);
            }
            *cosine = c[slot], *sine = s[slot];
        }
    };
    void point(float u, float v, SinCos &aroundMemo, SinCos &acrossMemo, Vec3 *P, Vec3 *dPdu,
               Vec3 *dPdv) const {
        float theta = u * thetaMax_;
        float ct, st;
        aroundMemo(theta, &ct, &st);
        switch (kind_) {
            case QuadricKind::Sphere: {
                float phi = phiMin_ + v * (phiMax_ - phiMin_);
                float cp, sp;
                acrossMemo(phi, &cp, &sp);
                *P = Vec3(r_ * ct * cp, r_ * st * cp, r_ * sp);
                *dPdu = thetaMax_ * Vec3(-r_ * st * cp, r_ * ct * cp, 0);
                *dPdv = (phiMax_ - phiMin_) * Vec3(-r_ * ct * sp, -r_ * st * sp, r_ * cp);
                break;
            }
            case QuadricKind::Cylinder:
                *P = Vec3(r_ * ct, r_ * st, zMin_ + v * (zMax_ - zMin_));
                *dPdu = thetaMax_ * Vec3(-r_ * st, r_ * ct, 0);
                *dPdv = Vec3(0, 0, zMax_ - zMin_);
                break;
            case QuadricKind::Cone: {
                float r = r_ * (1 - v);
                *P = Vec3(r * ct, r * st, v * zMax_);
                *dPdu = thetaMax_ * Vec3(-r * st, r * ct, 0);
                *dPdv = Vec3(-r_ * ct, -r_ * st, zMax_);
                break;
            }
            case QuadricKind::Disk: {
                float r = r_ * (1 - v);
                *P = Vec3(r * ct, r * st, zMax_);
                *dPdu = thetaMax_ * Vec3(-r * st, r * ct, 0);
                *dPdv = Vec3(-r_ * ct, -r_ * st, 0);
                break;
            }
            case QuadricKind::Paraboloid: {
                float z = zMin_ + v * (zMax_ - zMin_);
                float r = zMax_ != 0 ? r_ * std::sqrt(std::max(z / zMax_, 0.0f)) : 0;
                // dr/dz = r / (2z); guard the apex.
                float drdz = z > 0 ? r / (2 * z) : 0;
                *P = Vec3(r * ct, r * st, z);
                *dPdu = thetaMax_ * Vec3(-r * st, r * ct, 0);
                *dPdv = (zMax_ - zMin_) * Vec3(drdz * ct, drdz * st, 1);
                break;
            }
            case QuadricKind::Hyperboloid: {
                Vec3 p = lerp(p1_, p2_, v), d = p2_ - p1_;
                *P = Vec3(p.x * ct - p.y * st, p.x * st + p.y * ct, p.z);
                *dPdu = thetaMax_ * Vec3(-p.x * st - p.y * ct, p.x * ct - p.y * st, 0);
                *dPdv = Vec3(d.x * ct - d.y * st, d.x * st + d.y * ct, d.z);
                break;
            }
            case QuadricKind::Torus: {
                float phi = phiMin_ + v * (phiMax_ - phiMin_);
                float cp, sp;
                acrossMemo(phi, &cp, &sp);
                float r = r_ + rMinor_ * cp;
                *P = Vec3(r * ct, r * st, rMinor_ * sp);
                *dPdu = thetaMax_ * Vec3(-r * st, r * ct, 0);
                *dPdv = (phiMax_ - phiMin_) *
                        Vec3(-rMinor_ * sp * ct, -rMinor_ * sp * st, rMinor_ * cp);
                break;
            }
        }
    }

    QuadricKind kind_;
    float r_ = 1, rMinor_ = 0, zMin_ = 0, zMax_ = 0, phiMin_ = 0, phiMax_ = 0, thetaMax_ = 0;
    Vec3 p1_{0.0f}, p2_{0.0f};
};

}  // namespace

std::shared_ptr<Shape> makeQuadric(QuadricKind kind, const std::vector<float> &args) {
    return std::make_shared<Quadric>(kind, args);
}

}  // namespace penumbra
