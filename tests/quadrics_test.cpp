#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>

#include "renderer/geometry/shape.h"
#include "renderer/scene/attributes.h"

using namespace penumbra;

namespace {

// Evaluates a shape on a 7x7 grid of parameters and hands each point to `check`.
template <typename F>
void forGrid(const Shape &shape, F check) {
    std::vector<Vec2> uv;
    for (int j = 0; j <= 6; ++j)
        for (int i = 0; i <= 6; ++i) uv.push_back(Vec2(i / 6.0f, j / 6.0f));
    std::vector<Vec3> P(uv.size()), du(uv.size()), dv(uv.size());
    shape.evaluate(int(uv.size()), uv.data(), P.data(), du.data(), dv.data());
    for (size_t k = 0; k < uv.size(); ++k) check(uv[k], P[k], glm::cross(du[k], dv[k]));
}

}  // namespace

TEST_CASE("sphere points lie on the sphere and normals point outward") {
    auto s = makeQuadric(QuadricKind::Sphere, {2, -2, 2, 360});
    forGrid(*s, [](Vec2 uv, Vec3 P, Vec3 N) {
        CHECK(glm::length(P) == Approx(2).margin(1e-5));
        if (uv.y > 0 && uv.y < 1)
            CHECK(glm::dot(glm::normalize(N), P / 2.0f) == Approx(1).margin(1e-4));
    });
    // Sweep and z range: zmin/zmax clip phi, thetamax ends the sweep.
    auto cut = makeQuadric(QuadricKind::Sphere, {1, -0.5f, 0.5f, 90});
    forGrid(*cut, [](Vec2, Vec3 P, Vec3) {
        CHECK(P.z >= -0.5f - 1e-5f);
        CHECK(P.z <= 0.5f + 1e-5f);
        CHECK(P.x >= -1e-5f);
        CHECK(P.y >= -1e-5f);
    });
}

TEST_CASE("cylinder, cone, disk, paraboloid, hyperboloid and torus match their equations") {
    forGrid(*makeQuadric(QuadricKind::Cylinder, {1.5f, -1, 2, 360}), [](Vec2 uv, Vec3 P, Vec3 N) {
        CHECK(std::hypot(P.x, P.y) == Approx(1.5f).margin(1e-5));
        CHECK(P.z == Approx(-1 + 3 * uv.y).margin(1e-5));
        CHECK(glm::dot(glm::normalize(N), glm::normalize(Vec3(P.x, P.y, 0))) ==
              Approx(1).margin(1e-4));
    });
    forGrid(*makeQuadric(QuadricKind::Cone, {2, 1, 360}), [](Vec2, Vec3 P, Vec3 N) {
        CHECK(std::hypot(P.x, P.y) == Approx(1 - P.z / 2).margin(1e-5));
        if (P.z < 1.99f) {
            // Outward and up: the cone's normal leans toward +z by atan(r/h).
            Vec3 n = glm::normalize(N);
            Vec3 radial = glm::normalize(Vec3(P.x, P.y, 0));
            CHECK(glm::dot(n, radial) == Approx(2 / std::sqrt(5.0f)).margin(1e-4));
            CHECK(n.z == Approx(1 / std::sqrt(5.0f)).margin(1e-4));
        }
    });
    forGrid(*makeQuadric(QuadricKind::Disk, {0.5f, 2, 360}), [](Vec2 uv, Vec3 P, Vec3 N) {
        CHECK(P.z == 0.5f);
        CHECK(std::hypot(P.x, P.y) == Approx(2 * (1 - uv.y)).margin(1e-5));
        if (uv.y < 1) CHECK(glm::normalize(N).z == Approx(1).margin(1e-5));
    });
    forGrid(*makeQuadric(QuadricKind::Paraboloid, {1, 0, 2, 360}), [](Vec2, Vec3 P, Vec3 N) {
        // z = zmax (r / rmax)^2
        CHECK(P.z == Approx(2 * (P.x * P.x + P.y * P.y)).margin(1e-4));
        if (P.z > 0.01f) {
            // Normal of F = 2 r^2 - z: (4x, 4y, -1), outward means away from the axis.
            Vec3 g = glm::normalize(Vec3(4 * P.x, 4 * P.y, -1));
            CHECK(std::abs(glm::dot(glm::normalize(N), g)) == Approx(1).margin(1e-4));
        }
    });
    forGrid(*makeQuadric(QuadricKind::Hyperboloid, {1, 0, -1, 1, 1, 1, 360}),
            [](Vec2, Vec3 P, Vec3) {
                // The line (1,0,-1)-(1,1,1) swept about z: r^2 = 1 + ((z+1)/2)^2
                float t = (P.z + 1) / 2;
                CHECK(P.x * P.x + P.y * P.y == Approx(1 + t * t).margin(1e-4));
            });
    forGrid(*makeQuadric(QuadricKind::Torus, {2, 0.5f, 0, 360, 360}), [](Vec2, Vec3 P, Vec3 N) {
        float r = std::hypot(P.x, P.y);
        CHECK((r - 2) * (r - 2) + P.z * P.z == Approx(0.25f).margin(1e-4));
        // Outward from the tube's centre circle.
        Vec3 centre = Vec3(P.x, P.y, 0) * (2 / r);
        CHECK(glm::dot(glm::normalize(N), glm::normalize(P - centre)) == Approx(1).margin(1e-4));
    });
}

TEST_CASE("bicubic Bezier patch interpolates its corners and the bilinear patch is linear") {
    Vec3 cp[16];
    for (int j = 0; j < 4; ++j)
        for (int i = 0; i < 4; ++i)
            cp[j * 4 + i] = Vec3(i, j, (i == 1 || i == 2) && (j == 1 || j == 2) ? 1 : 0);
    Basis b = Basis::bezier();
    auto patch = makeBicubicPatch(cp, b, b);
    Vec2 uv[3] = {Vec2(0, 0), Vec2(1, 1), Vec2(0.5f, 0.5f)};
    Vec3 P[3];
    patch->evaluate(3, uv, P, nullptr, nullptr);
    CHECK(P[0] == Vec3(0, 0, 0));
    CHECK(P[1].x == Approx(3));
    CHECK(P[1].y == Approx(3));
    CHECK(P[2].z == Approx(0.5625f));  // (3/4 * 1)^2: Bernstein weights of the inner points
    Vec3 c[4] = {Vec3(0, 0, 0), Vec3(2, 0, 0), Vec3(0, 2, 0), Vec3(2, 2, 2)};
    auto bl = makeBilinearPatch(c);
    Vec2 mid(0.5f, 0.5f);
    Vec3 m;
    bl->evaluate(1, &mid, &m, nullptr, nullptr);
    CHECK(m == Vec3(1, 1, 0.5f));
}

TEST_CASE("a bicubic patch evaluates a point alike in a batch or alone, as the RI sum defines") {
    // Uneven control points and two different bases, so every weight and product matters.
    Vec3 cp[16];
    for (int k = 0; k < 16; ++k)
        cp[k] = Vec3(k % 4 + 0.1f * k, k / 4 - 0.03f * k * k, std::sin(0.7f * k));
    const Basis ub = Basis::catmullRom(), vb = Basis::bspline();
    auto patch = makeBicubicPatch(cp, ub, vb);
    // Eleven points: batches of the SIMD width and a tail, whatever that width is.
    std::vector<Vec2> uv;
    for (int i = 0; i < 11; ++i) uv.push_back(Vec2(i / 10.0f, std::fmod(0.37f * i, 1.0f)));
    const int n = int(uv.size());
    std::vector<Vec3> P(n), du(n), dv(n);
    patch->evaluate(n, uv.data(), P.data(), du.data(), dv.data());
    for (int i = 0; i < n; ++i) {
        Vec3 p1, du1, dv1;
        patch->evaluate(1, &uv[i], &p1, &du1, &dv1);
        CHECK(P[i] == p1);
        CHECK(du[i] == du1);
        CHECK(dv[i] == dv1);
        // The definition: sum over control points of wv[j] wu[k] P[j][k], in that order.
        float wu[4], dwu[4], wv[4], dwv[4];
        ub.weights(uv[i].x, wu, dwu);
        vb.weights(uv[i].y, wv, dwv);
        Vec3 p(0.0f), a(0.0f), b(0.0f);
        for (int j = 0; j < 4; ++j)
            for (int k = 0; k < 4; ++k) {
                p += wv[j] * wu[k] * cp[j * 4 + k];
                a += wv[j] * dwu[k] * cp[j * 4 + k];
                b += dwv[j] * wu[k] * cp[j * 4 + k];
            }
        CHECK(P[i] == p);
        CHECK(du[i] == a);
        CHECK(dv[i] == b);
    }
    // Positions alone (no derivatives asked for) are the same positions.
    std::vector<Vec3> Q(n);
    patch->evaluate(n, uv.data(), Q.data(), nullptr, nullptr);
    CHECK(Q == P);
}

TEST_CASE(
    "a quadric evaluates a point alike in a grid or alone (its sines are remembered by bits)") {
    for (auto [kind, args] :
         {std::pair{QuadricKind::Sphere, std::vector<float>{2, -2, 2, 360}},
          std::pair{QuadricKind::Torus, std::vector<float>{3, 1, 0, 360, 270}},
          std::pair{QuadricKind::Sphere, std::vector<float>{1, -0.5f, 1, -90}},
          std::pair{QuadricKind::Cylinder, std::vector<float>{1, -1, 1, 300}}}) {
        auto shape = makeQuadric(kind, args);
        // A grid (u repeats down columns, v along rows), signed zeros, and many distinct values
        // so the memo's slots collide.
        std::vector<Vec2> uv;
        for (int j = 0; j <= 9; ++j)
            for (int i = 0; i <= 9; ++i) uv.push_back(Vec2(i / 9.0f, j / 9.0f));
        for (int k = 0; k < 300; ++k)
            uv.push_back(Vec2(std::fmod(k * 0.6180339f, 1.0f), k / 300.0f));
        uv.push_back(Vec2(-0.0f, -0.0f));
        uv.push_back(Vec2(0.0f, 0.0f));
        const int n = int(uv.size());
        std::vector<Vec3> P(n), du(n), dv(n);
        shape->evaluate(n, uv.data(), P.data(), du.data(), dv.data());
        int wrong = 0;
        for (int i = 0; i < n; ++i) {
            Vec3 p, a, b;
            shape->evaluate(1, &uv[i], &p, &a, &b);
            wrong += std::memcmp(&p, &P[i], sizeof p) != 0 ||
                     std::memcmp(&a, &du[i], sizeof a) != 0 ||
                     std::memcmp(&b, &dv[i], sizeof b) != 0;
        }
        CHECK(wrong == 0);
    }
}
