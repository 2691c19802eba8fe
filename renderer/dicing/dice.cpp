// Dicing a piece: positions per motion key, with edges snapped to their final vertices so that
// neighbouring grids meet exactly, and the parameters of every vertex.
#include <cmath>

#include "renderer/dicing/dicer.h"
#include "renderer/scene/transform.h"

namespace penumbra {

namespace {

// Boundary vertex positions along one edge with S segments, for n >= S grid segments: each
// grid vertex takes the nearest vertex of the edge's polyline (so some coincide and their
// micropolygons narrow to triangles). A neighbour dicing the same edge at another n then has
// exactly the same boundary, vertex for vertex: evenly spaced points on the polyline would cut
// its corners (cracks), and points between its vertices, even on it, leave float-sized gaps
// that a sample can fall through. The vertices' parameters move with them (`uvOut`), so they
// are shaded where they lie.
void snapEdge(const ViewPrimitive &prim, const Edge &edge, int n, int key, Vec3 *out, Vec2 *uvOut,
              int stride) {
    int S = edge.segments();
    // An edge's vertices on the stack, but for a rare long one: this runs four times a grid.
    constexpr int Short = 64;
    Vec2 uvShort[Short];
    Vec3 PShort[Short];
    std::vector<Vec2> uvLong;
    std::vector<Vec3> PLong;
    if (S + 1 > Short) uvLong.resize(size_t(S) + 1), PLong.resize(size_t(S) + 1);
    Vec2 *uv = S + 1 > Short ? uvLong.data() : uvShort;
    Vec3 *P = S + 1 > Short ? PLong.data() : PShort;
    for (int k = 0; k <= S; ++k) uv[k] = edge.vertex(k);
    prim.positions(key, S + 1, uv, P);
    for (int i = 0; i <= n; ++i) {
        int k = S == 0 ? 0 : int((int64_t(i) * S + n / 2) / n);
        out[i * stride] = P[k];
        uvOut[i * stride] = uv[k];
    }
}

}  // namespace

Grid Dicer::dice(const Piece &piece) const {
    const ViewPrimitive &prim = *piece.primitive;
    // (At most a grid edge's worth: a piece diced at the limit of float parameters may be
    // larger; classify() holds every other piece's centre lines to that already.)
    LineRates ru = lineRates(prim, piece.param(0, 0.5f), piece.param(1, 0.5f));
    LineRates rv = lineRates(prim, piece.param(0.5f, 0), piece.param(0.5f, 1));
    int cu = std::min(ru.geometric, settings_.maxEdge),
        cv = std::min(rv.geometric, settings_.maxEdge);
    Grid g;
    g.primitive = &prim;
    // The centre lines count only where the interior bulges well beyond the edges.
    int eu = std::max(piece.edge[Bottom].rate(), piece.edge[Top].rate());
    int ev = std::max(piece.edge[Left].rate(), piece.edge[Right].rate());
    g.nu = std::max({eu, cu > eu + eu / 2 ? cu : 0, 1});
    g.nv = std::max({ev, cv > ev + ev / 2 ? cv : 0, 1});
    int nu = g.nu, nv = g.nv, n = g.vertexCount();
    // Blurred, the grid is shaded coarser than its outline is diced, in the proportion its
    // centre lines give (shadeGrid interpolates the rest).
    auto coarser = [](int n, LineRates r) {
        if (r.geometric <= 0 || r.shading >= r.geometric) return n;
        return std::max(1, int(std::ceil(double(n) * r.shading / r.geometric)));
    };
    g.shadeNu = coarser(nu, ru);
    g.shadeNv = coarser(nv, rv);

    std::vector<Vec2> uv(n);
    for (int j = 0; j <= nv; ++j)
        for (int i = 0; i <= nu; ++i)
            uv[j * (nu + 1) + i] = piece.param(float(i) / nu, float(j) / nv);

    // Positions per key, with the boundary snapped to the final edges.
    g.P.resize(prim.times.size());
    for (size_t key = 0; key < prim.times.size(); ++key) {
        std::vector<Vec3> &P = g.P[key];
        P.resize(n);
        prim.positions(int(key), n, uv.data(), P.data());
        snapEdge(prim, piece.edge[Bottom], nu, int(key), &P[0], &uv[0], 1);
        snapEdge(prim, piece.edge[Top], nu, int(key), &P[nv * (nu + 1)], &uv[nv * (nu + 1)], 1);
        snapEdge(prim, piece.edge[Left], nv, int(key), &P[0], &uv[0], nu + 1);
        snapEdge(prim, piece.edge[Right], nv, int(key), &P[nu], &uv[nu], nu + 1);
    }

    g.uv = std::move(uv);
    return g;
}

}  // namespace penumbra
