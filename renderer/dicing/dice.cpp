// Dicing a piece: positions per motion key (edges snapped to their final vertices so that
// neighbouring grids meet exactly) and the shading inputs at shutter open.
#include <cmath>

#include "renderer/dicing/dicer.h"
#include "renderer/scene/transform.h"

namespace penumbra {

namespace {

// Boundary vertex positions along one edge with S segments, resampled to n grid segments.
void snapEdge(const Primitive &prim, const Edge &edge, int n, int key, Vec3 *out, int stride) {
    int S = edge.segments();
    std::vector<Vec2> uv(S + 1);
    for (int k = 0; k <= S; ++k) uv[k] = edge.vertex(k);
    std::vector<Vec3> P(S + 1);
    prim.positions(key, S + 1, uv.data(), P.data());
    for (int i = 0; i <= n; ++i) {
        Vec3 p;
        if (S == n) {
            p = P[i];
        } else if (S == 0) {
            p = P[0];
        } else {
            // The coarser edge is a polyline; put the grid's vertices on it.
            float f = float(i) * S / n;
            int j = std::min(int(f), S - 1);
            p = i == n ? P[S] : lerp(P[j], P[j + 1], f - j);
        }
        out[i * stride] = p;
    }
}

void interpolateVar(const Shape &shape, const Primvar &var, int n, const Vec2 *uv, float *out) {
    int comps = var.decl.components();
    switch (var.decl.cls) {
        case VarClass::Constant:
        case VarClass::Uniform:
            for (int i = 0; i < n; ++i)
                for (int c = 0; c < comps; ++c) out[i * comps + c] = var.data[c];
            break;
        case VarClass::Vertex:
            shape.interpolateVertex(var, n, uv, out);
            break;
        default:
            interpolateCorners(var.data.data(), comps, n, uv, out);
            break;
    }
}

}  // namespace

Grid Dicer::dice(const Piece &piece) const {
    const Primitive &prim = *piece.primitive;
    const Attributes &attr = *prim.attributes;
    int cu = lineRate(prim, piece.param(0, 0.5f), piece.param(1, 0.5f));
    int cv = lineRate(prim, piece.param(0.5f, 0), piece.param(0.5f, 1));
    Grid g;
    g.primitive = &prim;
    // The centre lines count only where the interior bulges well beyond the edges.
    int eu = std::max(piece.edge[Bottom].rate(), piece.edge[Top].rate());
    int ev = std::max(piece.edge[Left].rate(), piece.edge[Right].rate());
    g.nu = std::max({eu, cu > eu + eu / 2 ? cu : 0, 1});
    g.nv = std::max({ev, cv > ev + ev / 2 ? cv : 0, 1});
    int nu = g.nu, nv = g.nv, n = g.vertexCount();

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
        snapEdge(prim, piece.edge[Bottom], nu, int(key), &P[0], 1);
        snapEdge(prim, piece.edge[Top], nu, int(key), &P[nv * (nu + 1)], 1);
        snapEdge(prim, piece.edge[Left], nv, int(key), &P[0], nu + 1);
        snapEdge(prim, piece.edge[Right], nv, int(key), &P[nu], nu + 1);
    }

    // Shading inputs at shutter open, from the deformation key in force then.
    int k;
    float f;
    findKey(prim.shapeTimes, prim.times[0], &k, &f);
    const Shape &shape = *prim.shapes[k];
    std::vector<Vec3> Pobj(n), du(n), dv(n);
    shape.evaluate(n, uv.data(), Pobj.data(), du.data(), dv.data());
    const Mat4 &m = prim.cameraFromObject[0];
    Mat4 normalMatrix = glm::transpose(glm::inverse(m));
    g.dPdu.resize(n), g.dPdv.resize(n), g.Ng.resize(n), g.N.resize(n);
    Vec2 centre = piece.param(0.5f, 0.5f);
    for (int i = 0; i < n; ++i) {
        Vec3 ng = glm::cross(du[i], dv[i]);
        if (glm::dot(ng, ng) < 1e-24f) {
            // Degenerate point (a pole, an apex): take the normal a little way inside.
            Vec2 q = uv[i] + (centre - uv[i]) * 1e-3f;
            Vec3 p, a, b;
            shape.evaluate(1, &q, &p, &a, &b);
            ng = glm::cross(a, b);
        }
        g.dPdu[i] = transformVector(m, du[i]);
        g.dPdv[i] = transformVector(m, dv[i]);
        Vec3 nc = transformNormal(normalMatrix, ng);
        g.Ng[i] = prim.flipNormals ? -nc : nc;
    }
    g.N = g.Ng;

    g.u.resize(n), g.v.resize(n);
    for (int i = 0; i < n; ++i) g.u[i] = uv[i].x, g.v[i] = uv[i].y;
    // Texture coordinates: RI's TextureCoordinates map of (u, v) unless s, t or st are given.
    g.s.resize(n), g.t.resize(n);
    const float *tc = attr.textureCoordinates;
    for (int i = 0; i < n; ++i) {
        float a = uv[i].x, b = uv[i].y;
        float w00 = (1 - a) * (1 - b), w10 = a * (1 - b), w01 = (1 - a) * b, w11 = a * b;
        g.s[i] = w00 * tc[0] + w10 * tc[2] + w01 * tc[4] + w11 * tc[6];
        g.t[i] = w00 * tc[1] + w10 * tc[3] + w01 * tc[5] + w11 * tc[7];
    }
    g.Cs.assign(n, attr.color);
    g.Os.assign(n, attr.opacity);

    std::vector<float> buffer;
    for (const Primvar &var : prim.shapes[0]->primvars) {
        int comps = var.decl.components();
        buffer.resize(size_t(n) * comps);
        interpolateVar(*prim.shapes[0], var, n, uv.data(), buffer.data());
        if (var.name == "st" && comps == 2) {
            for (int i = 0; i < n; ++i) g.s[i] = buffer[2 * i], g.t[i] = buffer[2 * i + 1];
        } else if (var.name == "s" && comps == 1) {
            g.s.assign(buffer.begin(), buffer.end());
        } else if (var.name == "t" && comps == 1) {
            g.t.assign(buffer.begin(), buffer.end());
        } else if ((var.name == "Cs" || var.name == "Os") && comps == 3) {
            std::vector<Color> &dst = var.name == "Cs" ? g.Cs : g.Os;
            for (int i = 0; i < n; ++i)
                dst[i] = Color(buffer[3 * i], buffer[3 * i + 1], buffer[3 * i + 2]);
        } else if (var.name == "N" && comps == 3) {
            for (int i = 0; i < n; ++i) {
                Vec3 nn = transformNormal(
                    normalMatrix, Vec3(buffer[3 * i], buffer[3 * i + 1], buffer[3 * i + 2]));
                g.N[i] = nn;
            }
        } else {
            GridVar gv;
            gv.name = var.name;
            gv.components = comps;
            gv.data = buffer;
            if (comps == 3 &&
                (var.decl.type == VarType::Point || var.decl.type == VarType::Vector)) {
                for (int i = 0; i < n; ++i) {
                    Vec3 x(buffer[3 * i], buffer[3 * i + 1], buffer[3 * i + 2]);
                    Vec3 y = var.decl.type == VarType::Point ? transformPoint(m, x)
                                                             : transformVector(m, x);
                    gv.data[3 * i] = y.x, gv.data[3 * i + 1] = y.y, gv.data[3 * i + 2] = y.z;
                }
            }
            g.vars.push_back(std::move(gv));
        }
    }
    return g;
}

}  // namespace penumbra
