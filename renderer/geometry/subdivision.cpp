#include "renderer/geometry/subdivision.h"

#include "renderer/util/random.h"

#include <algorithm>
#include <cstdint>
#include <memory>
#include <mutex>
#include <shared_mutex>

#include <opensubdiv/bfr/refinerSurfaceFactory.h>
#include <opensubdiv/bfr/surface.h>
#include <opensubdiv/bfr/surfaceFactoryCache.h>
#include <opensubdiv/far/topologyDescriptor.h>

namespace penumbra {

namespace {

using namespace OpenSubdiv;

// The threaded cache Bfr provides: faces may be initialised from several threads.
using SurfaceCache =
    Bfr::SurfaceFactoryCacheThreaded<std::shared_mutex, std::shared_lock<std::shared_mutex>,
                                     std::unique_lock<std::shared_mutex>>;
using Factory = Bfr::RefinerSurfaceFactory<SurfaceCache>;

// One mesh's limit surfaces: the refiner, the factory, and per face its surface and the patch
// points of every vertex-class variable (P first).
struct SubdivData {
    std::unique_ptr<Far::TopologyRefiner> refiner;
    std::unique_ptr<Factory> factory;
    std::vector<Bfr::Surface<float>> surfaces;
    std::vector<std::string> varNames;  // vertex variables, "P" first
    std::vector<int> varComps;
    std::vector<std::vector<std::vector<float>>> patch;  // [var][face] patch points
};

class SubdivFace : public Shape {
  public:
    // Our square maps bilinearly onto the face's parameters through four corners: a quad, a
    // quad sub-face of an n-gon, or (Loop) a triangle with its fourth corner collapsed.
    SubdivFace(std::shared_ptr<const SubdivData> data, int face, const Vec2 corners[4])
        : data_(std::move(data)), face_(face), c_{corners[0], corners[1], corners[2], corners[3]} {}

    uint64_t fingerprint() const override {
        const std::vector<float> &pts = data_->patch[0][face_];
        return hashFloats(&c_[0].x, 8, hashFloats(pts.data(), pts.size(), 0x5d + uint64_t(face_)));
    }

    void evaluate(int n, const Vec2 *uv, Vec3 *P, Vec3 *dPdu, Vec3 *dPdv) const override {
        const Bfr::Surface<float> &s = data_->surfaces[face_];
        const std::vector<float> &pts = data_->patch[0][face_];
        Bfr::Surface<float>::PointDescriptor desc(3);
        for (int i = 0; i < n; ++i) {
            Vec2 c = faceCoord(uv[i]);
            float coord[2] = {c.x, c.y}, p[3], a[3], b[3];
            s.Evaluate(coord, pts.data(), desc, p, a, b);
            P[i] = Vec3(p[0], p[1], p[2]);
            // Chain rule through the bilinear map from our square to the face's parameters.
            Vec3 Du(a[0], a[1], a[2]), Dv(b[0], b[1], b[2]);
            float su = uv[i].x, sv = uv[i].y;
            Vec2 dcds = (c_[1] - c_[0]) * (1 - sv) + (c_[3] - c_[2]) * sv;
            Vec2 dcdt = (c_[2] + (c_[3] - c_[2]) * su) - (c_[0] + (c_[1] - c_[0]) * su);
            if (dPdu) dPdu[i] = Du * dcds.x + Dv * dcds.y;
            if (dPdv) dPdv[i] = Du * dcdt.x + Dv * dcdt.y;
        }
    }

    void interpolateVertex(const Primvar &var, int n, const Vec2 *uv, float *out) const override {
        for (size_t k = 0; k < data_->varNames.size(); ++k) {
            if (data_->varNames[k] != var.name) continue;
            const Bfr::Surface<float> &s = data_->surfaces[face_];
            int comps = data_->varComps[k];
            Bfr::Surface<float>::PointDescriptor desc(comps);
            for (int i = 0; i < n; ++i) {
                Vec2 c = faceCoord(uv[i]);
                float coord[2] = {c.x, c.y};
                s.Evaluate(coord, data_->patch[k][face_].data(), desc, &out[i * comps]);
            }
            return;
        }
        Shape::interpolateVertex(var, n, uv, out);
    }

  private:
    Vec2 faceCoord(Vec2 uv) const {
        Vec2 bottom = c_[0] + (c_[1] - c_[0]) * uv.x, top = c_[2] + (c_[3] - c_[2]) * uv.x;
        return bottom + (top - bottom) * uv.y;
    }
    std::shared_ptr<const SubdivData> data_;
    int face_;
    Vec2 c_[4];
};

int argCount(const SubdivisionInput &in, size_t tag, int which) {
    return in.nargs[2 * tag + which];
}

}  // namespace

ShapeList buildSubdivisionMesh(const SubdivisionInput &in, const ParamList &params,
                               const SourceLocation &where, Diagnostics &diagnostics) {
    bool loop = in.scheme == "loop";
    if (!loop && in.scheme != "catmull-clark")
        throw RibError(where, "SubdivisionMesh: unknown scheme \"" + in.scheme + "\"");
    // Topology checks: OpenSubdiv must only ever see a valid mesh.
    size_t corners = 0;
    int maxIndex = -1;
    for (int n : in.nverts) {
        if (n < 3)
            throw RibError(where, "SubdivisionMesh: a face has " + std::to_string(n) + " vertices");
        if (loop && n != 3) throw RibError(where, "SubdivisionMesh \"loop\" needs triangles");
        corners += size_t(n);
    }
    if (corners != in.verts.size())
        throw RibError(where, "SubdivisionMesh: face sizes add up to " + std::to_string(corners) +
                                  ", but " + std::to_string(in.verts.size()) +
                                  " vertex indices are given");
    for (int v : in.verts) {
        if (v < 0) throw RibError(where, "SubdivisionMesh: negative vertex index");
        maxIndex = std::max(maxIndex, v);
    }
    if (in.nargs.size() != 2 * in.tags.size())
        throw RibError(where, "SubdivisionMesh: " + std::to_string(in.tags.size()) + " tags need " +
                                  std::to_string(2 * in.tags.size()) + " argument counts, got " +
                                  std::to_string(in.nargs.size()));
    size_t needInts = 0, needFloats = 0;
    for (size_t t = 0; t < in.tags.size(); ++t) {
        if (argCount(in, t, 0) < 0 || argCount(in, t, 1) < 0)
            throw RibError(where, "SubdivisionMesh: negative tag argument count");
        needInts += size_t(argCount(in, t, 0));
        needFloats += size_t(argCount(in, t, 1));
    }
    if (needInts != in.intargs.size() || needFloats != in.floatargs.size())
        throw RibError(where, "SubdivisionMesh: tags take " + std::to_string(needInts) +
                                  " integers and " + std::to_string(needFloats) + " floats, got " +
                                  std::to_string(in.intargs.size()) + " and " +
                                  std::to_string(in.floatargs.size()));
    // Non-manifold edges (more than two faces, or one face twice in the same direction), found
    // with the edges sorted so that repeats lie side by side (ordered maps of every edge took
    // longer than the rest of the checks together on a large mesh).
    {
        auto key = [](int a, int b) { return uint64_t(uint32_t(a)) << 32 | uint32_t(b); };
        auto fail = [&](uint64_t e) {
            throw RibError(where, "SubdivisionMesh: non-manifold edge " +
                                      std::to_string(uint32_t(e >> 32)) + "-" +
                                      std::to_string(uint32_t(e)));
        };
        std::vector<uint64_t> directed;
        directed.reserve(in.verts.size());
        size_t base = 0;
        for (int n : in.nverts) {
            for (int k = 0; k < n; ++k) {
                int a = in.verts[base + k], b = in.verts[base + (k + 1) % n];
                if (a == b)
                    throw RibError(where,
                                   "SubdivisionMesh: a face repeats vertex " + std::to_string(a));
                directed.push_back(key(a, b));
            }
            base += size_t(n);
        }
        std::sort(directed.begin(), directed.end());
        if (auto twice = std::adjacent_find(directed.begin(), directed.end());
            twice != directed.end())
            fail(*twice);
        for (uint64_t &e : directed) {
            uint32_t a = uint32_t(e >> 32), b = uint32_t(e);
            e = key(int(std::min(a, b)), int(std::max(a, b)));
        }
        std::sort(directed.begin(), directed.end());
        for (size_t i = 2; i < directed.size(); ++i)
            if (directed[i] == directed[i - 2]) fail(directed[i]);
    }

    PrimvarCounts counts;
    counts.uniform = in.nverts.size();
    counts.vertex = counts.varying = size_t(maxIndex + 1);
    counts.facevarying = corners;
    std::vector<Primvar> vars = collectPrimvars(params, counts, where, diagnostics);
    const Primvar *P = nullptr;
    for (const Primvar &v : vars)
        if (v.name == "P" && v.decl.components() == 3) P = &v;
    if (!P) throw RibError(where, "SubdivisionMesh has no \"P\"");
    if (P->data.size() / 3 != counts.vertex)
        throw RibError(where, "SubdivisionMesh: \"P\" has " + std::to_string(P->data.size() / 3) +
                                  " points, expected one per vertex (" +
                                  std::to_string(counts.vertex) + ")");

    // Tags: creases (vertex chains to edge pairs), corners, holes, interpolateboundary.
    std::vector<int> creasePairs, cornerVerts, holes;
    std::vector<float> creaseWeights, cornerWeights;
    Sdc::Options sdc;
    sdc.SetVtxBoundaryInterpolation(Sdc::Options::VTX_BOUNDARY_NONE);
    size_t ia = 0, fa = 0;
    for (size_t t = 0; t < in.tags.size(); ++t) {
        int ni = argCount(in, t, 0), nf = argCount(in, t, 1);
        const int *ints = in.intargs.data() + ia;
        const float *floats = in.floatargs.data() + fa;
        const std::string &tag = in.tags[t];
        auto checkVertex = [&](int v) {
            if (v < 0 || v > maxIndex)
                throw RibError(where, "SubdivisionMesh: tag \"" + tag + "\" names vertex " +
                                          std::to_string(v) + " out of range");
        };
        if (tag == "crease") {
            if (ni < 2 || nf < 1)
                throw RibError(where,
                               "SubdivisionMesh: \"crease\" needs 2+ vertices and a sharpness");
            for (int k = 0; k + 1 < ni; ++k) {
                checkVertex(ints[k]), checkVertex(ints[k + 1]);
                creasePairs.push_back(ints[k]);
                creasePairs.push_back(ints[k + 1]);
                creaseWeights.push_back(nf == ni - 1 ? floats[k] : floats[0]);
            }
        } else if (tag == "corner") {
            if (nf < 1) throw RibError(where, "SubdivisionMesh: \"corner\" needs a sharpness");
            for (int k = 0; k < ni; ++k) {
                checkVertex(ints[k]);
                cornerVerts.push_back(ints[k]);
                cornerWeights.push_back(nf == ni ? floats[k] : floats[0]);
            }
        } else if (tag == "hole") {
            for (int k = 0; k < ni; ++k) {
                if (ints[k] < 0 || ints[k] >= int(in.nverts.size()))
                    throw RibError(where, "SubdivisionMesh: hole names face " +
                                              std::to_string(ints[k]) + " out of range");
                holes.push_back(ints[k]);
            }
        } else if (tag == "interpolateboundary") {
            int mode = ni > 0 ? ints[0] : 1;
            // PRMan: 0 none, 1 edges and corners, 2 edges only.
            sdc.SetVtxBoundaryInterpolation(mode == 0 ? Sdc::Options::VTX_BOUNDARY_NONE
                                            : mode == 2
                                                ? Sdc::Options::VTX_BOUNDARY_EDGE_ONLY
                                                : Sdc::Options::VTX_BOUNDARY_EDGE_AND_CORNER);
        } else {
            diagnostics.warningOnce(
                "subdivtag:" + tag, where,
                "SubdivisionMesh tag \"" + tag + "\" is not supported; ignored");
        }
        ia += size_t(ni);
        fa += size_t(nf);
    }

    Far::TopologyDescriptor desc;
    desc.numVertices = maxIndex + 1;
    desc.numFaces = int(in.nverts.size());
    desc.numVertsPerFace = in.nverts.data();
    desc.vertIndicesPerFace = in.verts.data();
    desc.numCreases = int(creaseWeights.size());
    desc.creaseVertexIndexPairs = creasePairs.data();
    desc.creaseWeights = creaseWeights.data();
    desc.numCorners = int(cornerWeights.size());
    desc.cornerVertexIndices = cornerVerts.data();
    desc.cornerWeights = cornerWeights.data();
    desc.numHoles = int(holes.size());
    desc.holeIndices = holes.data();
    using RefinerFactory = Far::TopologyRefinerFactory<Far::TopologyDescriptor>;
    RefinerFactory::Options options(loop ? Sdc::SCHEME_LOOP : Sdc::SCHEME_CATMARK, sdc);
    auto data = std::make_shared<SubdivData>();
    data->refiner.reset(RefinerFactory::Create(desc, options));
    if (!data->refiner) throw RibError(where, "SubdivisionMesh: OpenSubdiv rejects the topology");
    Bfr::SurfaceFactory::Options factoryOptions;
    data->factory = std::make_unique<Factory>(*data->refiner, factoryOptions);

    // Vertex variables evaluate on the limit surface with P's stencils.
    data->varNames.push_back("P");
    data->varComps.push_back(3);
    std::vector<const Primvar *> vertexVars{P};
    for (const Primvar &v : vars)
        if (v.decl.cls == VarClass::Vertex && v.name != "P") {
            data->varNames.push_back(v.name);
            data->varComps.push_back(v.decl.components());
            vertexVars.push_back(&v);
        }
    int faces = int(in.nverts.size());
    data->surfaces.resize(faces);
    data->patch.assign(vertexVars.size(), std::vector<std::vector<float>>(faces));
    std::vector<bool> hasSurface(faces, false);
    for (int f = 0; f < faces; ++f) {
        if (!data->factory->FaceHasLimitSurface(f)) continue;  // holes
        if (!data->factory->InitVertexSurface(f, &data->surfaces[f])) continue;
        hasSurface[f] = true;
        const Bfr::Surface<float> &s = data->surfaces[f];
        for (size_t k = 0; k < vertexVars.size(); ++k) {
            int comps = data->varComps[k];
            std::vector<float> &pts = data->patch[k][f];
            pts.resize(size_t(s.GetNumPatchPoints()) * comps);
            Bfr::Surface<float>::PointDescriptor d(comps);
            s.PreparePatchPoints(vertexVars[k]->data.data(), d, pts.data(), d);
        }
    }

    // Shapes: a quad face is one; an n-gon is n quad sub-faces of Bfr's parameterization.
    ShapeList out;
    std::vector<int> faceStart(faces);
    for (int f = 0, c = 0; f < faces; c += in.nverts[f], ++f) faceStart[f] = c;
    auto corner = [&](const Primvar &v, int element, std::vector<float> &dst) {
        int comps = v.decl.components();
        dst.insert(dst.end(), v.data.begin() + size_t(element) * comps,
                   v.data.begin() + size_t(element + 1) * comps);
    };
    for (int f = 0; f < faces; ++f) {
        if (!hasSurface[f]) continue;
        Bfr::Parameterization param = data->surfaces[f].GetParameterization();
        int n = in.nverts[f];
        int pieces = param.HasSubFaces() ? n : 1;
        for (int sub = 0; sub < pieces; ++sub) {
            Vec2 c[4];
            const float unit[4][2] = {{0, 0}, {1, 0}, {0, 1}, {1, 1}};
            for (int k = 0; k < 4; ++k) {
                float uv[2];
                if (param.HasSubFaces())
                    param.ConvertNormalizedSubFaceToCoord(sub, unit[k], uv);
                else
                    uv[0] = unit[k][0], uv[1] = unit[k][1];
                c[k] = Vec2(uv[0], uv[1]);
            }
            // Triangles (Loop) map our square onto the triangle with a collapsed corner.
            if (param.GetType() == Bfr::Parameterization::TRI) c[3] = c[2];
            auto shape = std::make_shared<SubdivFace>(data, f, c);
            // Varying and facevarying values at the four corners of this (sub-)face: a face
            // vertex, an edge midpoint, or the face centre, linearly.
            for (const Primvar &v : vars) {
                if (v.name == "P") continue;
                Primvar s;
                s.name = v.name;
                s.decl = v.decl;
                int comps = v.decl.components();
                if (v.decl.cls == VarClass::Constant) {
                    s.data = v.data;
                } else if (v.decl.cls == VarClass::Uniform) {
                    corner(v, f, s.data);
                } else if (v.decl.cls == VarClass::Vertex) {
                    s.data = {};  // evaluated on the limit surface by the shape
                } else {
                    bool fv =
                        v.decl.cls == VarClass::FaceVarying || v.decl.cls == VarClass::FaceVertex;
                    auto elementOf = [&](int k) {
                        return fv ? faceStart[f] + k : in.verts[faceStart[f] + k];
                    };
                    for (int k = 0; k < 4; ++k) {
                        std::vector<float> acc(comps, 0.0f);
                        float uvc[2] = {c[k].x, c[k].y};
                        int count = 0;
                        for (int j = 0; j < n && count == 0; ++j) {
                            float vc[2];
                            param.GetVertexCoord(j, vc);
                            if (std::abs(vc[0] - uvc[0]) < 1e-5f &&
                                std::abs(vc[1] - uvc[1]) < 1e-5f) {
                                std::vector<float> tmp;
                                corner(v, elementOf(j), tmp);
                                acc = tmp, count = 1;
                            }
                        }
                        for (int j = 0; j < n && count == 0; ++j) {
                            float ec[2];
                            param.GetEdgeCoord(j, 0.5f, ec);
                            if (std::abs(ec[0] - uvc[0]) < 1e-5f &&
                                std::abs(ec[1] - uvc[1]) < 1e-5f) {
                                std::vector<float> a, b;
                                corner(v, elementOf(j), a);
                                corner(v, elementOf((j + 1) % n), b);
                                for (int q = 0; q < comps; ++q) acc[q] = 0.5f * (a[q] + b[q]);
                                count = 1;
                            }
                        }
                        if (count == 0)
                            for (int j = 0; j < n; ++j) {
                                std::vector<float> a;
                                corner(v, elementOf(j), a);
                                for (int q = 0; q < comps; ++q) acc[q] += a[q] / n;
                            }
                        s.data.insert(s.data.end(), acc.begin(), acc.end());
                    }
                    s.decl.cls = VarClass::Varying;
                }
                shape->primvars.push_back(std::move(s));
            }
            out.push_back(shape);
        }
    }
    return out;
}

}  // namespace penumbra
