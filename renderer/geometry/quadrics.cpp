// Sphere, Cylinder, Cone, Disk, Paraboloid, Hyperboloid and Torus with their sweeps (RI 3.2 5.2).
#include <cmath>

#include "renderer/geometry/shape.h"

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

    void evaluate(int n, const Vec2 *uv, Vec3 *P, Vec3 *dPdu, Vec3 *dPdv) const override {
        for (int i = 0; i < n; ++i) {
            Vec3 p, du, dv;
            point(uv[i].x, uv[i].y, &p, &du, &dv);
            P[i] = p;
            if (dPdu) dPdu[i] = du;
            if (dPdv) dPdv[i] = dv;
        }
    }

  private:
    void point(float u, float v, Vec3 *P, Vec3 *dPdu, Vec3 *dPdv) const {
        float theta = u * thetaMax_;
        float ct = std::cos(theta), st = std::sin(theta);
        switch (kind_) {
            case QuadricKind::Sphere: {
                float phi = phiMin_ + v * (phiMax_ - phiMin_);
                float cp = std::cos(phi), sp = std::sin(phi);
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
                float cp = std::cos(phi), sp = std::sin(phi);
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
