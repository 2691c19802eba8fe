// SubdivisionMesh through OpenSubdiv Bfr: limit points, creases, holes, watertightness, bad input.
#include <catch2/catch.hpp>

#include <opensubdiv/far/stencilTableFactory.h>
#include <opensubdiv/far/topologyDescriptor.h>

#include "helpers.h"
#include "renderer/geometry/subdivision.h"

using namespace penumbra;
using namespace OpenSubdiv;

namespace {

const std::vector<int> cubeCounts(6, 4);
const std::vector<int> cubeVerts = {0, 1, 3, 2, 2, 3, 5, 4, 4, 5, 7, 6,
                                    6, 7, 1, 0, 1, 7, 5, 3, 6, 0, 2, 4};
const std::vector<float> cubeP = {-1, -1, 1,  1, -1, 1,  -1, 1,  1,  1, 1,  1,
                                  -1, 1,  -1, 1, 1,  -1, -1, -1, -1, 1, -1, -1};

ParamList positions(const std::vector<float> &P) {
    ParamList p;
    Param q;
    q.name = "P";
    q.decl.cls = VarClass::Vertex;
    q.decl.type = VarType::Point;
    q.floats = P;
    p.params.push_back(q);
    return p;
}

ShapeList cube(std::vector<std::string> tags = {}, std::vector<int> nargs = {},
               std::vector<int> ints = {}, std::vector<float> floats = {}) {
    Diagnostics quiet;
    SubdivisionInput in{"catmull-clark", cubeCounts, cubeVerts, tags, nargs, ints, floats};
    return buildSubdivisionMesh(in, positions(cubeP), {"t.rib", 3}, quiet);
}

Vec3 at(const Shape &s, float u, float v) {
    Vec2 uv(u, v);
    Vec3 P;
    s.evaluate(1, &uv, &P, nullptr, nullptr);
    return P;
}

}  // namespace

TEST_CASE("limit positions match OpenSubdiv's own limit stencils") {
    ShapeList shapes = cube();
    REQUIRE(shapes.size() == 6);
    // An independent path: Far's limit stencils on an adaptively refined copy of the mesh.
    Far::TopologyDescriptor desc;
    desc.numVertices = 8;
    desc.numFaces = 6;
    desc.numVertsPerFace = cubeCounts.data();
    desc.vertIndicesPerFace = cubeVerts.data();
    Sdc::Options sdc;
    sdc.SetVtxBoundaryInterpolation(Sdc::Options::VTX_BOUNDARY_NONE);
    std::unique_ptr<Far::TopologyRefiner> refiner(
        Far::TopologyRefinerFactory<Far::TopologyDescriptor>::Create(
            desc, Far::TopologyRefinerFactory<Far::TopologyDescriptor>::Options(Sdc::SCHEME_CATMARK,
                                                                                sdc)));
    refiner->RefineAdaptive(Far::TopologyRefiner::AdaptiveOptions(6));
    const float us[3] = {0.2f, 0.5f, 0.9f}, vs[3] = {0.3f, 0.5f, 0.75f};
    for (int f = 0; f < 6; ++f) {
        // The Real<float> forms: the float-named factory downcasts to a type it never made.
        using Factory = Far::LimitStencilTableFactoryReal<float>;
        Factory::LocationArray loc;
        loc.ptexIdx = f;
        loc.numLocations = 3;
        loc.s = us;
        loc.t = vs;
        std::unique_ptr<const Far::LimitStencilTableReal<float>> table(
            Factory::Create(*refiner, Factory::LocationArrayVec{loc}));
        for (int k = 0; k < 3; ++k) {
            Far::LimitStencilReal<float> st = table->GetLimitStencil(k);
            Vec3 expected(0.0f);
            for (int j = 0; j < st.GetSize(); ++j) {
                int v = st.GetVertexIndices()[j];
                expected +=
                    st.GetWeights()[j] * Vec3(cubeP[3 * v], cubeP[3 * v + 1], cubeP[3 * v + 2]);
            }
            Vec3 got = at(*shapes[f], us[k], vs[k]);
            CHECK(glm::length(got - expected) < 1e-4f);
        }
    }
}

TEST_CASE("infinitely sharp creases keep the cube's edges") {
    // All twelve edges creased at sharpness 10 (RI's infinite), as vertex chains of two.
    std::vector<std::string> tags;
    std::vector<int> nargs, ints;
    std::vector<float> floats;
    std::set<std::pair<int, int>> edges;
    for (int f = 0; f < 6; ++f)
        for (int k = 0; k < 4; ++k) {
            int a = cubeVerts[4 * f + k], b = cubeVerts[4 * f + (k + 1) % 4];
            edges.insert({std::min(a, b), std::max(a, b)});
        }
    for (auto [a, b] : edges) {
        tags.push_back("crease");
        nargs.insert(nargs.end(), {2, 1});
        ints.insert(ints.end(), {a, b});
        floats.push_back(10);
    }
    ShapeList shapes = cube(tags, nargs, ints, floats);
    for (const auto &s : shapes)
        for (float t : {0.0f, 0.3f, 0.5f, 0.8f}) {
            // A face edge: two coordinates at +-1.
            Vec3 p = at(*s, t, 0);
            int onEdge = (std::abs(std::abs(p.x) - 1) < 1e-4f) +
                         (std::abs(std::abs(p.y) - 1) < 1e-4f) +
                         (std::abs(std::abs(p.z) - 1) < 1e-4f);
            CHECK(onEdge >= 2);
        }
    // Without creases the cube rounds: its face centres sink below 1.
    Vec3 centre = at(*cube()[0], 0.5f, 0.5f);
    CHECK(glm::length(centre) < 0.99f);
}

TEST_CASE("a hole removes its face, n-gons become quad sub-faces") {
    CHECK(cube({"hole"}, {1, 0}, {2}, {}).size() == 5);
    Diagnostics quiet;
    // A pentagon fan closed into a cap: the pentagon gives five sub-faces.
    SubdivisionInput in{
        "catmull-clark", {5}, {0, 1, 2, 3, 4}, {"interpolateboundary"}, {1, 0}, {1}, {}};
    std::vector<float> P;
    for (int k = 0; k < 5; ++k)
        P.insert(P.end(), {std::cos(k * 1.2566f), std::sin(k * 1.2566f), 0});
    ShapeList pent = buildSubdivisionMesh(in, positions(P), {"t.rib", 1}, quiet);
    CHECK(pent.size() == 5);
}

TEST_CASE("subdivision faces meet without cracks") {
    std::ostringstream rib;
    rib << "Format 96 96 1\nPixelSamples 4 4\nPixelFilter \"box\" 1 1\nProjection \"perspective\" "
           "\"fov\" 40\n"
        << "Option \"limits\" \"gridsize\" [16]\nWorldBegin\nSurface \"constant\"\n"
        << "AttributeBegin\nColor [1 0 0]\nTranslate 0 0 20\nPolygon \"P\" [-50 -50 0 50 -50 0 50 "
           "50 0 -50 50 0]\n"
        << "AttributeEnd\nColor [1 1 1]\nTranslate 0 0 3.2\nRotate 30 1 1 0\nSubdivisionMesh "
           "\"catmull-clark\" [";
    for (int c : cubeCounts) rib << c << " ";
    rib << "] [";
    for (int v : cubeVerts) rib << v << " ";
    rib << "] \"P\" [";
    for (float p : cubeP) rib << p << " ";
    rib << "]\nWorldEnd\n";
    FrameResult r = test::renderRib(rib.str());
    int checked = 0;
    for (int y = 0; y < 96; ++y)
        for (int x = 0; x < 96; ++x) {
            float dx = x + 0.5f - 48, dy = y + 0.5f - 48;
            if (dx * dx + dy * dy > 22 * 22) continue;
            ++checked;
            REQUIRE(r.film->pixel(x, y)[1] == 1.0f);
        }
    CHECK(checked > 1000);
}

TEST_CASE("bad subdivision topology is a FILE:LINE error") {
    auto error = [](SubdivisionInput in, std::vector<float> P) {
        Diagnostics quiet;
        try {
            buildSubdivisionMesh(in, positions(P), {"t.rib", 7}, quiet);
        } catch (const RibError &e) {
            return e.where().line;
        }
        return -1;
    };
    std::vector<float> P(3 * 5, 0.0f);
    for (int k = 0; k < 5; ++k) P[3 * k] = float(k), P[3 * k + 1] = float(k * k % 3);
    // Three triangles on one edge; two on one edge in the same direction (the same two the
    // other way round are a mesh); a repeated vertex.
    CHECK(error({"catmull-clark", {3, 3, 3}, {0, 1, 2, 1, 0, 3, 0, 1, 4}, {}, {}, {}, {}}, P) == 7);
    std::vector<float> four(P.begin(), P.begin() + 12);
    CHECK(error({"catmull-clark", {3, 3}, {0, 1, 2, 0, 1, 3}, {}, {}, {}, {}}, four) == 7);
    CHECK(error({"catmull-clark", {3, 3}, {0, 1, 2, 1, 0, 3}, {}, {}, {}, {}}, four) == -1);
    CHECK(error({"catmull-clark", {4}, {0, 1, 1, 2}, {}, {}, {}, {}},
                std::vector<float>(P.begin(), P.begin() + 9)) == 7);
    // A vertex index beyond "P".
    CHECK(error({"catmull-clark", {3}, {0, 1, 9}, {}, {}, {}, {}}, P) == 7);
    // Tag counts that do not add up.
    CHECK(error({"catmull-clark", {3}, {0, 1, 2}, {"crease"}, {3, 1}, {0, 1}, {5}}, P) == 7);
    CHECK(error({"catmull-clark", {3}, {0, 1, 2}, {"crease"}, {2}, {0, 1}, {5}}, P) == 7);
    // A hole out of range, a face of two vertices, an unknown scheme.
    CHECK(error({"catmull-clark", {3}, {0, 1, 2}, {"hole"}, {1, 0}, {4}, {}}, P) == 7);
    CHECK(error({"catmull-clark", {2}, {0, 1}, {}, {}, {}, {}}, P) == 7);
    CHECK(error({"bilinear-ish", {3}, {0, 1, 2}, {}, {}, {}, {}}, P) == 7);
    std::vector<float> three(P.begin(), P.begin() + 9);
    CHECK(error({"catmull-clark", {3}, {0, 1, 2}, {}, {}, {}, {}}, three) == -1);
}

TEST_CASE("a SubdivisionMesh in a motion block deforms, under a moving transform it moves") {
    std::string mesh =
        "SubdivisionMesh \"catmull-clark\" [3 3 3 3] [0 1 3 1 2 3 2 0 3 2 1 0] \"P\" ";
    auto scenes = test::parseScenes("Shutter 0 1\nWorldBegin\nMotionBegin [0 1]\n" + mesh +
                                    "[1 0 0 -0.5 1 0 -0.5 -1 0 0 0 1]\n" + mesh +
                                    "[1 0 0 -0.5 1.5 0 -0.5 -1 0 0 0 1]\nMotionEnd\nMotionBegin [0 "
                                    "1]\nTranslate 0 0 0\nTranslate 1 0 0\n"
                                    "MotionEnd\n" +
                                    mesh + "[1 0 0 -0.5 1 0 -0.5 -1 0 0 0 1]\nWorldEnd\n");
    const auto &prims = scenes.at(0)->primitives;
    // A tetrahedron: four triangles, three quad sub-faces each.
    REQUIRE(prims.size() == 24);
    CHECK(prims[0].shapes.size() == 2);  // deformation keys
    CHECK(prims[0].times.size() == 2);
    CHECK(prims[12].shapes.size() == 1);  // rigid, with transform keys
    CHECK(prims[12].times.size() == 2);
    CHECK(transformPoint(prims[12].worldFromObject[1], Vec3(0)).x == Approx(1));
}

TEST_CASE("Loop subdivision of a triangle mesh gives one shape per triangle inside its hull") {
    Diagnostics quiet;
    std::vector<float> P = {1, 0, 0, -0.5f, 1, 0, -0.5f, -1, 0, 0, 0, 1};
    SubdivisionInput in{"loop", {3, 3, 3, 3}, {0, 1, 3, 1, 2, 3, 2, 0, 3, 2, 1, 0}, {}, {}, {}, {}};
    ShapeList shapes = buildSubdivisionMesh(in, positions(P), {"t.rib", 1}, quiet);
    REQUIRE(shapes.size() == 4);
    for (const auto &s : shapes)
        for (float u : {0.0f, 0.3f, 0.7f})
            for (float v : {0.0f, 0.4f, 1.0f}) {
                Vec3 p = at(*s, u, v);
                CHECK(isFinite(p));
                // The limit surface shrinks inside the control hull (a tetrahedron).
                CHECK(p.z >= -1e-4f);
                CHECK(p.z <= 1.0f);
                CHECK(p.x <= 1.0f);
            }
    SubdivisionInput quads{"loop", {4}, {0, 1, 2, 3}, {}, {}, {}, {}};
    CHECK_THROWS_AS(buildSubdivisionMesh(quads, positions(P), {"t.rib", 1}, quiet), RibError);
}
