#include "renderer/geometry/triangulate.h"

#include <algorithm>

namespace penumbra {

Vec3 loopNormal(const std::vector<Vec3> &P, const std::vector<int> &loop) {
    Vec3 n(0.0f);
    for (size_t i = 0; i < loop.size(); ++i) {
        const Vec3 &a = P[loop[i]], &b = P[loop[(i + 1) % loop.size()]];
        n.x += (a.y - b.y) * (a.z + b.z);
        n.y += (a.z - b.z) * (a.x + b.x);
        n.z += (a.x - b.x) * (a.y + b.y);
    }
    return n;
}

namespace {

double cross2(const glm::dvec2 &o, const glm::dvec2 &a, const glm::dvec2 &b) {
    return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}

bool pointInTriangle(const glm::dvec2 &p, const glm::dvec2 &a, const glm::dvec2 &b,
                     const glm::dvec2 &c) {
    double d1 = cross2(a, b, p), d2 = cross2(b, c, p), d3 = cross2(c, a, p);
    return d1 >= 0 && d2 >= 0 && d3 >= 0;
}

}  // namespace

std::vector<std::array<int, 3>> triangulatePolygon(const std::vector<Vec3> &P,
                                                   const std::vector<std::vector<int>> &loops) {
    std::vector<std::array<int, 3>> tris;
    if (loops.empty() || loops[0].size() < 3) return tris;
    Vec3 n = loopNormal(P, loops[0]);
    if (glm::dot(n, n) == 0) return tris;
    // Project to the plane of the dominant normal axis.
    int axis = std::abs(n.x) > std::abs(n.y) ? (std::abs(n.x) > std::abs(n.z) ? 0 : 2)
                                             : (std::abs(n.y) > std::abs(n.z) ? 1 : 2);
    auto project = [&](int i) {
        const Vec3 &p = P[i];
        glm::dvec2 q = axis == 0   ? glm::dvec2(p.y, p.z)
                       : axis == 1 ? glm::dvec2(p.z, p.x)
                                   : glm::dvec2(p.x, p.y);
        return q;
    };
    auto signedArea = [&](const std::vector<int> &loop) {
        double a = 0;
        for (size_t i = 0; i < loop.size(); ++i)
            a += cross2(glm::dvec2(0), project(loop[i]), project(loop[(i + 1) % loop.size()]));
        return a;
    };
    std::vector<int> poly = loops[0];
    bool outerCCW = signedArea(poly) > 0;
    if (!outerCCW) std::reverse(poly.begin(), poly.end());

    // Holes clockwise, bridged from their rightmost vertex to a visible outer vertex.
    std::vector<std::vector<int>> holes(loops.begin() + 1, loops.end());
    for (auto &h : holes)
        if (h.size() >= 3 && signedArea(h) > 0) std::reverse(h.begin(), h.end());
    std::sort(holes.begin(), holes.end(), [&](const auto &a, const auto &b) {
        auto maxX = [&](const std::vector<int> &l) {
            double m = -1e300;
            for (int i : l) m = std::max(m, project(i).x);
            return m;
        };
        return maxX(a) > maxX(b);
    });
    for (const auto &hole : holes) {
        if (hole.size() < 3) continue;
        size_t hi = 0;
        for (size_t i = 1; i < hole.size(); ++i)
            if (project(hole[i]).x > project(hole[hi]).x) hi = i;
        glm::dvec2 h = project(hole[hi]);
        // Nearest outer vertex to the right that no edge hides (good enough for simple input).
        size_t best = 0;
        double bestD = 1e300;
        for (size_t i = 0; i < poly.size(); ++i) {
            glm::dvec2 q = project(poly[i]);
            if (q.x < h.x) continue;
            bool blocked = false;
            for (size_t e = 0; e < poly.size() && !blocked; ++e) {
                glm::dvec2 a = project(poly[e]), b = project(poly[(e + 1) % poly.size()]);
                if (e == i || (e + 1) % poly.size() == i) continue;
                double d1 = cross2(h, q, a), d2 = cross2(h, q, b);
                double d3 = cross2(a, b, h), d4 = cross2(a, b, q);
                if (d1 * d2 < 0 && d3 * d4 < 0) blocked = true;
            }
            double d = glm::length(q - h);
            if (!blocked && d < bestD) bestD = d, best = i;
        }
        std::vector<int> merged(poly.begin(), poly.begin() + best + 1);
        for (size_t k = 0; k <= hole.size(); ++k) merged.push_back(hole[(hi + k) % hole.size()]);
        merged.insert(merged.end(), poly.begin() + best, poly.end());
        poly = std::move(merged);
    }

    // Ear clipping.
    std::vector<int> v = poly;
    int guard = int(v.size()) * int(v.size()) + 10;
    while (v.size() > 3 && guard-- > 0) {
        bool clipped = false;
        for (size_t i = 0; i < v.size(); ++i) {
            int ia = v[(i + v.size() - 1) % v.size()], ib = v[i], ic = v[(i + 1) % v.size()];
            glm::dvec2 a = project(ia), b = project(ib), c = project(ic);
            if (cross2(a, b, c) <= 0) continue;  // reflex or flat
            bool empty = true;
            for (int j : v) {
                if (j == ia || j == ib || j == ic) continue;
                glm::dvec2 p = project(j);
                if (p == a || p == b || p == c) continue;  // bridge duplicates
                if (pointInTriangle(p, a, b, c)) {
                    empty = false;
                    break;
                }
            }
            if (!empty) continue;
            tris.push_back({ia, ib, ic});
            v.erase(v.begin() + i);
            clipped = true;
            break;
        }
        if (!clipped) {
            // Only flat or self-intersecting remains: drop a flat vertex or give up.
            size_t flat = v.size();
            for (size_t i = 0; i < v.size(); ++i)
                if (cross2(project(v[(i + v.size() - 1) % v.size()]), project(v[i]),
                           project(v[(i + 1) % v.size()])) == 0)
                    flat = i;
            if (flat == v.size()) break;
            v.erase(v.begin() + flat);
        }
    }
    if (v.size() == 3 && cross2(project(v[0]), project(v[1]), project(v[2])) > 0)
        tris.push_back({v[0], v[1], v[2]});
    if (!outerCCW)
        for (auto &t : tris) std::swap(t[1], t[2]);
    return tris;
}

}  // namespace penumbra
