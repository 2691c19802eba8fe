#include "renderer/geometry/builders.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>

#include "renderer/geometry/triangulate.h"

namespace penumbra {

std::vector<Primvar> collectPrimvars(const ParamList &params, const PrimvarCounts &counts,
                                     const SourceLocation &where, Diagnostics &diagnostics) {
    std::vector<Primvar> out;
    for (const Param &p : params.params) {
        if (!p.declared) {
            diagnostics.warningOnce("undeclared:" + p.name, where,
                                    "undeclared primitive variable \"" + p.name + "\" ignored");
            continue;
        }
        if (p.decl.type == VarType::String) continue;
        size_t expected = 1;
        switch (p.decl.cls) {
            case VarClass::Constant:
                expected = 1;
                break;
            case VarClass::Uniform:
                expected = counts.uniform;
                break;
            case VarClass::Varying:
                expected = counts.varying;
                break;
            case VarClass::Vertex:
                expected = counts.vertex;
                break;
            case VarClass::FaceVarying:
            case VarClass::FaceVertex:
                expected = counts.facevarying;
                break;
        }
        size_t got = p.floats.size() / size_t(p.decl.components());
        if (got != expected)
            throw RibError(where, "primitive variable \"" + p.name + "\" has " +
                                      std::to_string(got) + " values, expected " +
                                      std::to_string(expected));
        Primvar v;
        v.name = p.name;
        v.decl = p.decl;
        v.data = p.floats;
        out.push_back(std::move(v));
    }
    return out;
}

namespace {

// Positions from "P" or "Pw" (homogeneous, divided through): one per vertex, whatever class
// they were declared with (a "uniform point P" holds too few).
std::vector<Vec3> positionsOf(const std::vector<Primvar> &vars, size_t vertices,
                              const SourceLocation &where) {
    for (const Primvar &v : vars) {
        if ((v.name == "P" || v.name == "Pw") && v.data.size() / v.decl.components() != vertices)
            throw RibError(where, "\"" + v.name + "\" has " +
                                      std::to_string(v.data.size() / v.decl.components()) +
                                      " points, expected one per vertex (" +
                                      std::to_string(vertices) + ")");
        if (v.name == "P" && v.decl.components() == 3) {
            std::vector<Vec3> P(v.data.size() / 3);
            for (size_t i = 0; i < P.size(); ++i)
                P[i] = Vec3(v.data[3 * i], v.data[3 * i + 1], v.data[3 * i + 2]);
            return P;
        }
        if (v.name == "Pw" && v.decl.components() == 4) {
            std::vector<Vec3> P(v.data.size() / 4);
            for (size_t i = 0; i < P.size(); ++i) {
                float w = v.data[4 * i + 3];
                if (w == 0) throw RibError(where, "\"Pw\" has a zero weight");
                P[i] = Vec3(v.data[4 * i], v.data[4 * i + 1], v.data[4 * i + 2]) / w;
                if (!std::isfinite(P[i].x) || !std::isfinite(P[i].y) || !std::isfinite(P[i].z))
                    throw RibError(where, "\"Pw\" has a weight too small for its point");
            }
            return P;
        }
    }
    throw RibError(where, "geometry has no \"P\"");
}

// Which source element each class reads for one shape.
struct SliceIndices {
    int uniform = 0;
    std::vector<int> varying, vertex, facevarying;
};

std::vector<Primvar> sliceVars(const std::vector<Primvar> &vars, const SliceIndices &ix) {
    std::vector<Primvar> out;
    for (const Primvar &v : vars) {
        if (v.name == "P" || v.name == "Pw") continue;
        int c = v.decl.components();
        Primvar s;
        s.name = v.name;
        s.decl = v.decl;
        const VarClass cls = v.decl.cls;
        s.data.reserve(size_t(c) * (cls == VarClass::Constant || cls == VarClass::Uniform ? 1
                                    : cls == VarClass::Varying ? ix.varying.size()
                                    : cls == VarClass::Vertex  ? ix.vertex.size()
                                                               : ix.facevarying.size()));
        auto take = [&](int element) {
            s.data.insert(s.data.end(), v.data.begin() + size_t(element) * c,
                          v.data.begin() + size_t(element + 1) * c);
        };
        switch (v.decl.cls) {
            case VarClass::Constant:
                take(0);
                break;
            case VarClass::Uniform:
                take(ix.uniform);
                break;
            case VarClass::Varying:
                for (int e : ix.varying) take(e);
                break;
            case VarClass::Vertex:
                for (int e : ix.vertex) take(e);
                break;
            default:
                for (int e : ix.facevarying) take(e);
                s.decl.cls = VarClass::Varying;  // four corners once sliced
                break;
        }
        out.push_back(std::move(s));
    }
    return out;
}

// A varying "st" over one shape's corners: s from s0 to s1 along u, t from t0 to t1 along v.
Primvar cornerST(float s0, float s1, float t0, float t1) {
    Primvar st;
    st.name = "st";
    st.decl.cls = VarClass::Varying;
    st.decl.type = VarType::Float;
    st.decl.arraySize = 2;
    for (int dj = 0; dj < 2; ++dj)
        for (int di = 0; di < 2; ++di) {
            st.data.push_back(di ? s1 : s0);
            st.data.push_back(dj ? t1 : t0);
        }
    return st;
}

bool hasVar(const std::vector<Primvar> &vars, const char *name) {
    for (const Primvar &v : vars)
        if (v.name == name) return true;
    return false;
}

}  // namespace

ShapeList buildQuadric(QuadricKind kind, const std::vector<float> &args, const ParamList &params,
                       const SourceLocation &where, Diagnostics &diagnostics) {
    std::vector<Primvar> vars = collectPrimvars(params, PrimvarCounts{}, where, diagnostics);
    auto shape = makeQuadric(kind, args);
    SliceIndices ix;
    ix.varying = ix.vertex = ix.facevarying = {0, 1, 2, 3};
    shape->primvars = sliceVars(vars, ix);
    return {shape};
}

ShapeList buildPatch(const std::string &type, const ParamList &params, const Attributes &attrs,
                     const SourceLocation &where, Diagnostics &diagnostics) {
    bool bicubic = type == "bicubic";
    if (!bicubic && type != "bilinear")
        throw RibError(where, "Patch: unknown type \"" + type + "\"");
    PrimvarCounts counts;
    counts.vertex = bicubic ? 16 : 4;
    std::vector<Primvar> vars = collectPrimvars(params, counts, where, diagnostics);
    std::vector<Vec3> P = positionsOf(vars, counts.vertex, where);
    SliceIndices ix;
    ix.varying = ix.facevarying = {0, 1, 2, 3};
    std::shared_ptr<Shape> shape;
    if (bicubic) {
        shape = makeBicubicPatch(P.data(), attrs.uBasis, attrs.vBasis);
        ix.vertex.resize(16);
        std::iota(ix.vertex.begin(), ix.vertex.end(), 0);
    } else {
        shape = makeBilinearPatch(P.data());
        ix.vertex = {0, 1, 2, 3};
    }
    shape->primvars = sliceVars(vars, ix);
    return {shape};
}

ShapeList buildPatchMesh(const std::string &type, int nu, const std::string &uwrap, int nv,
                         const std::string &vwrap, const ParamList &params, const Attributes &attrs,
                         const SourceLocation &where, Diagnostics &diagnostics) {
    bool bicubic = type == "bicubic";
    if (!bicubic && type != "bilinear")
        throw RibError(where, "PatchMesh: unknown type \"" + type + "\"");
    bool uper = uwrap == "periodic", vper = vwrap == "periodic";
    if ((!uper && uwrap != "nonperiodic") || (!vper && vwrap != "nonperiodic"))
        throw RibError(where, "PatchMesh: wrap must be \"periodic\" or \"nonperiodic\"");
    int ustep = bicubic ? attrs.uBasis.step : 1, vstep = bicubic ? attrs.vBasis.step : 1;
    auto patches = [&](int n, bool periodic, int step) {
        if (!bicubic) return periodic ? n : n - 1;
        return periodic ? n / step : (n - 4) / step + 1;
    };
    int minimum = bicubic ? 4 : 2;
    if (nu < (uper ? 1 : minimum) || nv < (vper ? 1 : minimum))
        throw RibError(where, "PatchMesh: too few control points (" + std::to_string(nu) + " x " +
                                  std::to_string(nv) + ")");
    int npu = patches(nu, uper, ustep), npv = patches(nv, vper, vstep);
    if (npu < 1 || npv < 1) throw RibError(where, "PatchMesh: no complete patch");
    int nvaryU = uper ? npu : npu + 1, nvaryV = vper ? npv : npv + 1;
    PrimvarCounts counts;
    counts.uniform = size_t(npu) * npv;
    counts.vertex = size_t(nu) * nv;
    counts.varying = counts.facevarying = size_t(nvaryU) * nvaryV;
    std::vector<Primvar> vars = collectPrimvars(params, counts, where, diagnostics);
    std::vector<Vec3> P = positionsOf(vars, counts.vertex, where);
    bool addST = !hasVar(vars, "st") && !hasVar(vars, "s") && !hasVar(vars, "t");

    ShapeList out;
    for (int pv = 0; pv < npv; ++pv)
        for (int pu = 0; pu < npu; ++pu) {
            SliceIndices ix;
            ix.uniform = pv * npu + pu;
            ix.varying.reserve(4), ix.vertex.reserve(bicubic ? 16 : 4);
            for (int dj = 0; dj < 2; ++dj)
                for (int di = 0; di < 2; ++di)
                    ix.varying.push_back(((pv + dj) % nvaryV) * nvaryU + (pu + di) % nvaryU);
            ix.facevarying = ix.varying;
            std::shared_ptr<Shape> shape;
            if (bicubic) {
                Vec3 cp[16];
                for (int j = 0; j < 4; ++j)
                    for (int k = 0; k < 4; ++k) {
                        int idx = ((pv * vstep + j) % nv) * nu + (pu * ustep + k) % nu;
                        cp[j * 4 + k] = P[idx];
                        ix.vertex.push_back(idx);
                    }
                shape = makeBicubicPatch(cp, attrs.uBasis, attrs.vBasis);
            } else {
                Vec3 cp[4];
                int c = 0;
                for (int j = 0; j < 2; ++j)
                    for (int k = 0; k < 2; ++k) {
                        int idx = ((pv + j) % nv) * nu + (pu + k) % nu;
                        cp[c++] = P[idx];
                        ix.vertex.push_back(idx);
                    }
                shape = makeBilinearPatch(cp);
            }
            shape->primvars = sliceVars(vars, ix);
            // Texture coordinates run over the whole mesh, as RI defines u and v there.
            if (addST)
                shape->primvars.push_back(cornerST(float(pu) / npu, float(pu + 1) / npu,
                                                   float(pv) / npv, float(pv + 1) / npv));
            out.push_back(shape);
        }
    return out;
}

ShapeList buildPolygons(const std::vector<std::vector<std::vector<int>>> &polygons,
                        const ParamList &params, const SourceLocation &where,
                        Diagnostics &diagnostics) {
    int maxIndex = -1;
    size_t corners = 0;
    for (const auto &poly : polygons)
        for (const auto &loop : poly) {
            for (int i : loop) {
                if (i < 0) throw RibError(where, "negative vertex index " + std::to_string(i));
                maxIndex = std::max(maxIndex, i);
            }
            corners += loop.size();
        }
    PrimvarCounts counts;
    counts.uniform = polygons.size();
    counts.vertex = counts.varying = size_t(maxIndex + 1);
    counts.facevarying = corners;
    std::vector<Primvar> vars = collectPrimvars(params, counts, where, diagnostics);
    std::vector<Vec3> P = positionsOf(vars, counts.vertex, where);
    if (int(P.size()) <= maxIndex)
        throw RibError(where, "vertex index " + std::to_string(maxIndex) + " out of range (" +
                                  std::to_string(P.size()) + " points)");

    ShapeList out;
    size_t cornerBase = 0;
    for (size_t p = 0; p < polygons.size(); ++p) {
        const auto &loops = polygons[p];
        // Face-varying index of each (loop, corner): corners are numbered in order.
        std::map<std::pair<size_t, size_t>, int> fv;
        size_t c = cornerBase;
        for (size_t l = 0; l < loops.size(); ++l)
            for (size_t k = 0; k < loops[l].size(); ++k) fv[{l, k}] = int(c++);
        // Triangulate over corner ids so face-varying values follow the corners.
        std::vector<Vec3> cornerP;
        std::vector<int> cornerVertex, cornerFv;
        std::vector<std::vector<int>> cornerLoops;
        for (size_t l = 0; l < loops.size(); ++l) {
            std::vector<int> loop;
            for (size_t k = 0; k < loops[l].size(); ++k) {
                loop.push_back(int(cornerP.size()));
                cornerP.push_back(P[loops[l][k]]);
                cornerVertex.push_back(loops[l][k]);
                cornerFv.push_back(fv[{l, k}]);
            }
            cornerLoops.push_back(loop);
        }
        cornerBase = c;
        auto emit = [&](const int idx[4]) {
            Vec3 cp[4] = {cornerP[idx[0]], cornerP[idx[1]], cornerP[idx[2]], cornerP[idx[3]]};
            auto shape = makeBilinearPatch(cp);
            SliceIndices ix;
            ix.uniform = int(p);
            ix.vertex.reserve(4), ix.facevarying.reserve(4);
            for (int k = 0; k < 4; ++k) {
                ix.vertex.push_back(cornerVertex[idx[k]]);
                ix.facevarying.push_back(cornerFv[idx[k]]);
            }
            ix.varying = ix.vertex;
            shape->primvars = sliceVars(vars, ix);
            out.push_back(shape);
        };
        // A convex planar quad stays one bilinear patch; everything else becomes triangles.
        if (loops.size() == 1 && loops[0].size() == 4) {
            Vec3 n = loopNormal(cornerP, cornerLoops[0]);
            bool convex = glm::dot(n, n) > 0;
            for (int k = 0; k < 4 && convex; ++k) {
                Vec3 e = glm::cross(cornerP[(k + 1) % 4] - cornerP[k],
                                    cornerP[(k + 2) % 4] - cornerP[(k + 1) % 4]);
                if (glm::dot(e, n) <= 0) convex = false;
            }
            if (convex) {
                const int quad[4] = {0, 1, 3, 2};
                emit(quad);
                continue;
            }
        }
        for (const auto &t : triangulatePolygon(cornerP, cornerLoops)) {
            const int tri[4] = {t[0], t[1], t[2], t[2]};
            emit(tri);
        }
    }
    return out;
}

}  // namespace penumbra

namespace penumbra {

namespace {

// A width per varying value (or one, constant; one per curve, uniform) from "width" or
// "constantwidth"; RI's default is 1.
struct Widths {
    const Primvar *var = nullptr;
    float constant = 1;
    float at(int curve, int varying) const {
        if (!var) return constant;
        if (var->decl.cls == VarClass::Constant) return var->data[0];
        if (var->decl.cls == VarClass::Uniform) return var->data[size_t(curve)];
        return var->data[size_t(varying)];
    }
};

Widths widthsOf(const std::vector<Primvar> &vars, const SourceLocation &where) {
    Widths w;
    for (const Primvar &v : vars) {
        if ((v.name != "width" && v.name != "constantwidth") || v.decl.components() != 1) continue;
        if (v.decl.cls == VarClass::Vertex || v.decl.cls == VarClass::FaceVarying ||
            v.decl.cls == VarClass::FaceVertex)
            throw RibError(where, "\"" + v.name + "\" must be constant, uniform or varying");
        for (float x : v.data)
            if (!(x >= 0) || !std::isfinite(x))
                throw RibError(where, "\"" + v.name + "\" must be finite and not negative");
        w.var = &v;
        if (v.decl.cls == VarClass::Constant) w.constant = v.data[0];
        if (v.name == "width") break;  // varying widths win over a constant one
    }
    return w;
}

const Primvar *normalsOf(const std::vector<Primvar> &vars) {
    for (const Primvar &v : vars)
        if (v.name == "N" && v.decl.components() == 3 && v.decl.cls == VarClass::Varying) return &v;
    return nullptr;
}

size_t pointsGiven(const ParamList &params) {
    if (const Param *p = params.find("P")) return p->floats.size() / 3;
    if (const Param *p = params.find("Pw")) return p->floats.size() / 4;
    return 0;
}

}  // namespace

ShapeList buildCurves(const std::string &type, const std::vector<int> &nvertices,
                      const std::string &wrap, const ParamList &params, const Attributes &attrs,
                      const Facing &facing, const SourceLocation &where, Diagnostics &diagnostics) {
    bool cubic = type == "cubic";
    if (!cubic && type != "linear")
        throw RibError(where, "Curves: type is \"linear\" or \"cubic\", not \"" + type + "\"");
    bool periodic = wrap == "periodic";
    if (!periodic && wrap != "nonperiodic")
        throw RibError(where, "Curves: wrap must be \"periodic\" or \"nonperiodic\"");
    if (nvertices.empty()) throw RibError(where, "Curves: no curves");
    int vstep = cubic ? attrs.vBasis.step : 1;
    std::vector<int> segments, varyings;
    size_t vertexCount = 0, varyingCount = 0;
    for (int nv : nvertices) {
        int segs = !cubic ? (periodic ? nv : nv - 1) : periodic ? nv / vstep : (nv - 4) / vstep + 1;
        if (nv < (cubic ? 4 : 2) || segs < 1)
            throw RibError(where, "Curves: a " + type + " curve of " + std::to_string(nv) +
                                      " vertices has no complete segment");
        segments.push_back(segs);
        varyings.push_back(cubic ? (periodic ? segs : segs + 1) : nv);
        vertexCount += size_t(nv);
        varyingCount += size_t(varyings.back());
    }
    PrimvarCounts counts;
    counts.uniform = nvertices.size();
    counts.vertex = vertexCount;
    counts.varying = counts.facevarying = varyingCount;
    std::vector<Primvar> vars = collectPrimvars(params, counts, where, diagnostics);
    std::vector<Vec3> P = positionsOf(vars, counts.vertex, where);
    Widths widths = widthsOf(vars, where);
    const Primvar *N = normalsOf(vars);

    ShapeList out;
    size_t vertexBase = 0, varyingBase = 0;
    for (size_t c = 0; c < nvertices.size(); ++c) {
        int nv = nvertices[c], nvary = varyings[c];
        for (int seg = 0; seg < segments[c]; ++seg) {
            SliceIndices ix;
            ix.uniform = int(c);
            int a = int(varyingBase) + seg, b = int(varyingBase) + (seg + 1) % nvary;
            ix.varying = ix.facevarying = {a, a, b, b};
            int order = cubic ? 4 : 2;
            ix.vertex.reserve(size_t(order));
            Vec3 cp[4];
            for (int k = 0; k < order; ++k) {
                int idx = int(vertexBase) + (cubic ? (seg * vstep + k) % nv : (seg + k) % nv);
                cp[k] = P[size_t(idx)];
                ix.vertex.push_back(idx);
            }
            Vec3 normals[2];
            if (N)
                for (int e = 0; e < 2; ++e) {
                    int i = e == 0 ? a : b;
                    normals[e] = Vec3(N->data[3 * i], N->data[3 * i + 1], N->data[3 * i + 2]);
                }
            auto shape = makeCurveRibbon(order, cp, attrs.vBasis, widths.at(int(c), a),
                                         widths.at(int(c), b), N ? normals : nullptr, facing);
            shape->primvars = sliceVars(vars, ix);
            out.push_back(shape);
        }
        vertexBase += size_t(nv);
        varyingBase += size_t(nvary);
    }
    return out;
}

ShapeList buildPoints(const ParamList &params, const Facing &facing, const SourceLocation &where,
                      Diagnostics &diagnostics) {
    PrimvarCounts counts;
    counts.uniform = 1;
    counts.vertex = counts.varying = counts.facevarying = pointsGiven(params);
    if (counts.vertex == 0) throw RibError(where, "Points: no \"P\"");
    std::vector<Primvar> vars = collectPrimvars(params, counts, where, diagnostics);
    std::vector<Vec3> P = positionsOf(vars, counts.vertex, where);
    Widths widths = widthsOf(vars, where);
    ShapeList out;
    for (size_t i = 0; i < P.size(); ++i) {
        SliceIndices ix;
        ix.uniform = 0;
        ix.varying = ix.vertex = ix.facevarying = {int(i), int(i), int(i), int(i)};
        auto shape = makePointDisk(P[i], widths.at(0, int(i)) / 2, facing);
        shape->primvars = sliceVars(vars, ix);
        out.push_back(shape);
    }
    return out;
}

}  // namespace penumbra

namespace penumbra {

namespace {

// A NURBS direction checked at the RIB boundary: order, knots non-decreasing and finite, and a
// parameter range within the knots' valid part.
void checkNurbsDirection(const char *dir, int n, int order, const std::vector<float> &knots,
                         float lo, float hi, const SourceLocation &where) {
    auto fail = [&](const std::string &what) {
        throw RibError(where, std::string("NuPatch: ") + dir + " " + what);
    };
    if (order < 1 || order > MaxNurbsOrder)
        fail("order must lie in 1.." + std::to_string(MaxNurbsOrder));
    if (n < order) fail("needs at least order (" + std::to_string(order) + ") control points");
    if (knots.size() != size_t(n + order))
        fail("needs " + std::to_string(n + order) + " knots, got " + std::to_string(knots.size()));
    for (size_t k = 0; k < knots.size(); ++k) {
        if (!std::isfinite(knots[k])) fail("knots must be finite");
        if (k > 0 && knots[k] < knots[k - 1]) fail("knots must not decrease");
    }
    if (!(lo < hi) || lo < knots[size_t(order - 1)] || hi > knots[size_t(n)])
        fail("range [" + formatNumber(lo) + ", " + formatNumber(hi) + "] must lie within [" +
             formatNumber(knots[size_t(order - 1)]) + ", " + formatNumber(knots[size_t(n)]) + "]");
}

// The spans of one direction that meet [lo, hi]: their knot index and clipped range.
std::vector<std::pair<int, NurbsSpan>> nurbsSpans(int n, int order, const std::vector<float> &t,
                                                  float lo, float hi) {
    std::vector<std::pair<int, NurbsSpan>> out;
    for (int i = order - 1; i < n; ++i) {
        float a = std::max(t[size_t(i)], lo), b = std::min(t[size_t(i + 1)], hi);
        if (!(t[size_t(i)] < t[size_t(i + 1)]) || !(a < b)) continue;
        NurbsSpan s;
        s.order = order;
        s.knots.assign(t.begin() + (i - order + 1), t.begin() + (i + order + 1));
        s.lo = a, s.hi = b;
        out.push_back({i, s});
    }
    return out;
}

}  // namespace

ShapeList buildNuPatch(int nu, int uorder, const std::vector<float> &uknot, float umin, float umax,
                       int nv, int vorder, const std::vector<float> &vknot, float vmin, float vmax,
                       const ParamList &params, const Attributes &attrs,
                       const SourceLocation &where, Diagnostics &diagnostics) {
    checkNurbsDirection("u", nu, uorder, uknot, umin, umax, where);
    std::shared_ptr<const TrimRegion> trim;
    if (attrs.trim) {
        auto sensed = std::make_shared<TrimRegion>(*attrs.trim);
        sensed->setOutside(attrs.trimOutside);
        trim = sensed;
    }
    checkNurbsDirection("v", nv, vorder, vknot, vmin, vmax, where);
    int segU = nu - uorder + 1, segV = nv - vorder + 1;
    PrimvarCounts counts;
    counts.uniform = size_t(segU) * segV;
    counts.vertex = size_t(nu) * nv;
    counts.varying = counts.facevarying = size_t(segU + 1) * (segV + 1);
    std::vector<Primvar> vars = collectPrimvars(params, counts, where, diagnostics);
    std::vector<Vec3> P = positionsOf(vars, counts.vertex, where);  // checks the count
    std::vector<Vec4> Pw(P.size());
    bool rational = false;
    for (const Primvar &v : vars)
        if (v.name == "Pw" && v.decl.components() == 4) {
            rational = true;
            for (size_t k = 0; k < Pw.size(); ++k)
                Pw[k] =
                    Vec4(v.data[4 * k], v.data[4 * k + 1], v.data[4 * k + 2], v.data[4 * k + 3]);
        }
    if (!rational)
        for (size_t k = 0; k < P.size(); ++k) Pw[k] = Vec4(P[k], 1.0f);
    bool addST = !hasVar(vars, "st") && !hasVar(vars, "s") && !hasVar(vars, "t");

    ShapeList out;
    auto spansU = nurbsSpans(nu, uorder, uknot, umin, umax);
    auto spansV = nurbsSpans(nv, vorder, vknot, vmin, vmax);
    for (const auto &[iv, sv] : spansV)
        for (const auto &[iu, su] : spansU) {
            int cu = iu - (uorder - 1), cv = iv - (vorder - 1);  // the segment's place
            SliceIndices ix;
            ix.uniform = cv * segU + cu;
            ix.varying.reserve(4), ix.vertex.reserve(size_t(uorder) * size_t(vorder));
            for (int dj = 0; dj < 2; ++dj)
                for (int di = 0; di < 2; ++di)
                    ix.varying.push_back((cv + dj) * (segU + 1) + cu + di);
            ix.facevarying = ix.varying;
            std::vector<Vec4> controls;
            controls.reserve(size_t(uorder) * size_t(vorder));
            for (int b = 0; b < vorder; ++b)
                for (int a = 0; a < uorder; ++a) {
                    int idx = (cv + b) * nu + (cu + a);
                    controls.push_back(Pw[size_t(idx)]);
                    ix.vertex.push_back(idx);
                }
            auto shape = makeNurbsSegment(su, sv, std::move(controls), trim);
            shape->primvars = sliceVars(vars, ix);
            // s and t are the NURBS parameters, as RI defines them for NuPatch.
            if (addST) shape->primvars.push_back(cornerST(su.lo, su.hi, sv.lo, sv.hi));
            out.push_back(shape);
        }
    return out;
}

}  // namespace penumbra
