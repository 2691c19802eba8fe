#include "renderer/shade/inputs.h"

#include "renderer/scene/transform.h"

namespace penumbra {

ShadingBatch ShadingPoints::batch() {
    ShadingBatch b;
    b.size = size;
    b.P = P.data(), b.N = N.data(), b.Ng = Ng.data(), b.I = I.data();
    b.dPdu = dPdu.data(), b.dPdv = dPdv.data();
    b.u = u.data(), b.v = v.data(), b.s = s.data(), b.t = t.data();
    b.dsdx = dsdx.data(), b.dtdx = dtdx.data(), b.dsdy = dsdy.data(), b.dtdy = dtdy.data();
    b.Cs = Cs.data(), b.Os = Os.data();
    for (const PointVar &v : vars) b.vars.push_back({v.name, v.components, v.data.data()});
    b.time = time.empty() ? nullptr : time.data();
    b.shadingTime = shadingTime;
    if (!sampleIndex.empty()) {
        b.sampleIndex = sampleIndex.data();
        b.sampleSeed = sampleSeed.data();
        b.pixelSamples = pixelSamples;
    }
    if (!coneWidth.empty()) b.coneWidth = coneWidth.data(), b.coneSpread = coneSpread.data();
    b.Ci = Ci.data(), b.Oi = Oi.data();
    b.gridNu = gridNu, b.gridNv = gridNv;
    b.worldFromObject = &worldFromObject;
    b.outputs = &outputs;
    return b;
}

namespace {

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

// Object-space position and derivatives at one point, deformation keys interpolated.
void surfaceAt(const Primitive &prim, Vec2 uv, float time, Vec3 *P, Vec3 *du, Vec3 *dv) {
    int k;
    float f;
    findKey(prim.shapeTimes, time, &k, &f);
    prim.shapes[k]->evaluate(1, &uv, P, du, dv);
    if (f > 0 && k + 1 < int(prim.shapes.size())) {
        Vec3 p1, du1, dv1;
        prim.shapes[k + 1]->evaluate(1, &uv, &p1, &du1, &dv1);
        *P = lerp(*P, p1, f), *du = lerp(*du, du1, f), *dv = lerp(*dv, dv1, f);
    }
}

// RI's TextureCoordinates map of (u, v): s and t unless the primitive gives s, t or st.
void mappedCoordinates(const Attributes &attr, int n, const Vec2 *uv, float *s, float *t) {
    const float *tc = attr.textureCoordinates;
    for (int i = 0; i < n; ++i) {
        float a = uv[i].x, b = uv[i].y;
        float w00 = (1 - a) * (1 - b), w10 = a * (1 - b), w01 = (1 - a) * b, w11 = a * b;
        s[i] = w00 * tc[0] + w10 * tc[2] + w01 * tc[4] + w11 * tc[6];
        t[i] = w00 * tc[1] + w10 * tc[3] + w01 * tc[5] + w11 * tc[7];
    }
}

}  // namespace

void textureCoordinates(const Primitive &prim, int n, const Vec2 *uv, float *s, float *t) {
    mappedCoordinates(*prim.attributes, n, uv, s, t);
    std::vector<float> buffer;
    for (const Primvar &var : prim.shapes[0]->primvars) {
        int comps = var.decl.components();
        bool st = var.name == "st" && comps == 2;
        if (!st && !((var.name == "s" || var.name == "t") && comps == 1)) continue;
        buffer.resize(size_t(n) * comps);
        interpolateVar(*prim.shapes[0], var, n, uv, buffer.data());
        for (int i = 0; i < n; ++i) {
            if (st)
                s[i] = buffer[2 * i], t[i] = buffer[2 * i + 1];
            else
                (var.name == "s" ? s : t)[i] = buffer[i];
        }
    }
}

void evaluateShadingInputs(const Primitive &prim, int n, const Vec2 *uv, const float *times,
                           float time, ShadingPoints &g) {
    const Attributes &attr = *prim.attributes;
    g.size = n;
    g.gridNu = g.gridNv = 0;
    g.worldFromObject = prim.worldFromObjectAt(time);
    g.P.resize(n), g.dPdu.resize(n), g.dPdv.resize(n), g.Ng.resize(n), g.N.resize(n);
    g.I.resize(n);
    // Positions and derivatives in object space, where the world-space ones go (each point is
    // moved to world space in place): one deformation key for all, or per point.
    Vec3 *Pobj = g.P.data(), *du = g.dPdu.data(), *dv = g.dPdv.data();
    bool deforms = prim.shapes.size() > 1;
    int key0 = 0;
    if (!times || !deforms) {
        float f;
        findKey(prim.shapeTimes, time, &key0, &f);
        if (times || f == 0 || key0 + 1 >= int(prim.shapes.size())) {
            prim.shapes[key0]->evaluate(n, uv, Pobj, du, dv);
        } else {
            for (int i = 0; i < n; ++i) surfaceAt(prim, uv[i], time, &Pobj[i], &du[i], &dv[i]);
        }
    } else {
        for (int i = 0; i < n; ++i) surfaceAt(prim, uv[i], times[i], &Pobj[i], &du[i], &dv[i]);
    }
    const Shape &shape = *prim.shapes[key0];
    // To world space: one transform for all, or each point's own when it moves.
    bool perPoint = times && prim.isMoving();
    const Mat4 m0 = prim.worldFromObjectAt(time), n0 = glm::transpose(glm::inverse(m0));
    Mat4 m = m0, normalMatrix = n0;
    for (int i = 0; i < n; ++i) {
        if (perPoint) {
            m = prim.worldFromObjectAt(times[i]);
            normalMatrix = glm::transpose(glm::inverse(m));
        }
        Vec3 ng = glm::cross(du[i], dv[i]);
        if (glm::dot(ng, ng) <= 1e-12f * glm::dot(du[i], du[i]) * glm::dot(dv[i], dv[i])) {
            // Degenerate point (a pole, an apex: the derivatives are parallel or vanish, at any
            // scale): take the normal a little way inside, its limit there.
            Vec2 q = uv[i] + (Vec2(0.5f) - uv[i]) * 1e-3f;
            Vec3 p, a, b;
            shape.evaluate(1, &q, &p, &a, &b);
            ng = glm::cross(a, b);
        }
        Pobj[i] = transformPoint(m, Pobj[i]);
        du[i] = transformVector(m, du[i]);
        dv[i] = transformVector(m, dv[i]);
        Vec3 nw = transformNormal(normalMatrix, ng);
        g.Ng[i] = prim.flipNormals ? -nw : nw;
    }
    g.N = g.Ng;
    if (times)
        g.time.assign(times, times + n);
    else
        g.time.clear();
    g.shadingTime = time;

    g.u.resize(n), g.v.resize(n);
    for (int i = 0; i < n; ++i) g.u[i] = uv[i].x, g.v[i] = uv[i].y;
    g.s.resize(n), g.t.resize(n);
    mappedCoordinates(attr, n, uv, g.s.data(), g.t.data());
    g.Cs.assign(n, attr.color);
    g.Os.assign(n, attr.opacity);
    g.Ci.assign(n, Color(0.0f));
    g.Oi.assign(n, Color(1.0f));

    g.vars.clear();
    std::vector<float> buffer;
    for (const Primvar &var : prim.shapes[0]->primvars) {
        int comps = var.decl.components();
        buffer.resize(size_t(n) * comps);
        interpolateVar(*prim.shapes[0], var, n, uv, buffer.data());
        // Variables in object space: at the point's own time when it moves (as P is).
        auto toWorld = [&](int i, Vec3 x, VarType type) {
            Mat4 mi = perPoint ? prim.worldFromObjectAt(times[i]) : m0;
            if (type == VarType::Point) return transformPoint(mi, x);
            if (type == VarType::Normal)
                return transformNormal(perPoint ? glm::transpose(glm::inverse(mi)) : n0, x);
            return transformVector(mi, x);
        };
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
            for (int i = 0; i < n; ++i)
                g.N[i] = toWorld(i, Vec3(buffer[3 * i], buffer[3 * i + 1], buffer[3 * i + 2]),
                                 VarType::Normal);
        } else {
            PointVar pv;
            pv.name = var.name;
            pv.components = comps;
            pv.data = buffer;
            VarType type = var.decl.type;
            if (comps == 3 &&
                (type == VarType::Point || type == VarType::Vector || type == VarType::Normal)) {
                for (int i = 0; i < n; ++i) {
                    Vec3 y =
                        toWorld(i, Vec3(buffer[3 * i], buffer[3 * i + 1], buffer[3 * i + 2]), type);
                    pv.data[3 * i] = y.x, pv.data[3 * i + 1] = y.y, pv.data[3 * i + 2] = y.z;
                }
            }
            g.vars.push_back(std::move(pv));
        }
    }
}

}  // namespace penumbra
