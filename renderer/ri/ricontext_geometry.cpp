// Geometry and texture-making requests of the RI context.
#include <algorithm>
#include <array>
#include <filesystem>
#include <map>
#include <sstream>
#include <string_view>

#include "renderer/geometry/subdivision.h"
#include "renderer/image/imagefile.h"
#include "renderer/ri/ricontext.h"
#include "renderer/rib/args.h"
#include "shading/envmap.h"

namespace penumbra {

// Request names compare as views: inline, without a call per literal.
using namespace std::literals;

namespace {

size_t pointCount(const ParamList &p, const Request &req) {
    if (const Param *P = p.find("P")) return P->floats.size() / 3;
    if (const Param *Pw = p.find("Pw")) return Pw->floats.size() / 4;
    throw RibError(req.where, req.name + " has no \"P\"");
}

std::vector<int> checkCounts(const Request &req, std::vector<int> counts, int minimum,
                             const char *what) {
    for (int c : counts)
        if (c < minimum)
            throw RibError(req.where, req.name + ": " + what + " must be at least " +
                                          std::to_string(minimum) + ", got " + std::to_string(c));
    return counts;
}

size_t sum(const std::vector<int> &v) {
    size_t s = 0;
    for (int x : v) s += size_t(x);
    return s;
}

}  // namespace

bool RiContext::handleGeometry(const Request &req, std::optional<uint64_t> cacheKey) {
    const std::string &n = req.name;
    // The same request as in this frame or the last one: the same shapes (addShapes keeps new
    // ones under the key).
    shapeKey_.reset();
    if (cacheKey) {
        if (const ShapeList *shapes = shapes_->find(*cacheKey)) {
            addShapes(req, *shapes);
            return true;
        }
        shapeKey_ = cacheKey;
    }
    static const std::map<std::string, std::pair<QuadricKind, int>> quadrics = {
        {"Sphere", {QuadricKind::Sphere, 4}},
        {"Cylinder", {QuadricKind::Cylinder, 4}},
        {"Cone", {QuadricKind::Cone, 3}},
        {"Disk", {QuadricKind::Disk, 3}},
        {"Paraboloid", {QuadricKind::Paraboloid, 4}},
        {"Hyperboloid", {QuadricKind::Hyperboloid, 7}},
        {"Torus", {QuadricKind::Torus, 5}}};
    if (auto q = quadrics.find(n); q != quadrics.end()) {
        size_t i = 0;
        auto args = numberArgs(req, &i, size_t(q->second.second));
        // Sweeps beyond a full turn would be diced as that many turns: clamp them (RI's
        // thetamax lies within -360..360), once with a warning.
        auto clampAngle = [&](float &a, float lo, float hi, const char *what) {
            if (a >= lo && a <= hi) return;
            float c = std::clamp(a, lo, hi);
            diagnostics_.warningOnce("sweep:" + n, req.where,
                                     n + ": " + what + " " + formatNumber(a) +
                                         " lies beyond a full turn; clamped to " + formatNumber(c));
            a = c;
        };
        clampAngle(args.back(), -360, 360, "thetamax");
        if (q->second.first == QuadricKind::Torus) {
            clampAngle(args[2], -360, 360, "phimin");
            clampAngle(args[3], args[2] - 360, args[2] + 360, "phimax");
        }
        ParamList p = parseParamList(req, i, declarations_);
        addShapes(req, buildQuadric(q->second.first, args, p, req.where, diagnostics_));
        return true;
    }
    if (n == "Patch"sv) {
        size_t i = 0;
        std::string type = stringArg(req, &i);
        ParamList p = parseParamList(req, i, declarations_);
        addShapes(req, buildPatch(type, p, *attributes_, req.where, diagnostics_));
        return true;
    }
    if (n == "Curves"sv || n == "Points"sv) {
        // Camera-facing geometry turns toward the camera as it stands now (at shutter open).
        Mat4 objectFromCamera = glm::inverse(currentCameraFromObject());
        Facing facing;
        facing.orthographic = options_.projection == ProjectionKind::Orthographic;
        facing.eye = transformPoint(objectFromCamera, Vec3(0.0f));
        Vec3 view = transformVector(objectFromCamera, Vec3(0, 0, 1));
        facing.view = glm::length(view) > 0 ? glm::normalize(view) : Vec3(0, 0, 1);
        size_t i = 0;
        if (n == "Points"sv) {
            ParamList p = parseParamList(req, 0, declarations_);
            addShapes(req, buildPoints(p, facing, req.where, diagnostics_));
            return true;
        }
        std::string type = stringArg(req, &i);
        std::vector<int> nvertices = intArrayArg(req, &i);
        for (int v : nvertices)
            if (v < 1 || v > 10000000)
                throw RibError(req.where, "Curves: vertex counts must lie in 1..10000000");
        std::string wrap = stringArg(req, &i);
        ParamList p = parseParamList(req, i, declarations_);
        addShapes(req, buildCurves(type, nvertices, wrap, p, *attributes_, facing, req.where,
                                   diagnostics_));
        return true;
    }
    if (n == "Geometry"sv) {
        size_t i = 0;
        std::string type = stringArg(req, &i);
        if (type == "teapot") {
            addShapes(req, buildTeapot());
        } else {
            diagnostics_.warningOnce("geometry:" + type, req.where,
                                     "Geometry \"" + type + "\" is not built in; ignored");
        }
        return true;
    }
    if (n == "NuPatch"sv) {
        size_t i = 0;
        int nu = wholeNumber(req, numberArgs(req, &i, 1)[0], 1, 1e7, "nu");
        int uorder = wholeNumber(req, numberArgs(req, &i, 1)[0], 1, MaxNurbsOrder, "uorder");
        std::vector<float> uknot = arrayArg(req, &i);
        auto urange = numberArgs(req, &i, 2);
        int nv = wholeNumber(req, numberArgs(req, &i, 1)[0], 1, 1e7, "nv");
        int vorder = wholeNumber(req, numberArgs(req, &i, 1)[0], 1, MaxNurbsOrder, "vorder");
        std::vector<float> vknot = arrayArg(req, &i);
        auto vrange = numberArgs(req, &i, 2);
        ParamList p = parseParamList(req, i, declarations_);
        addShapes(
            req, buildNuPatch(nu, uorder, uknot, urange[0], urange[1], nv, vorder, vknot, vrange[0],
                              vrange[1], p, *attributes_, req.where, diagnostics_));
        return true;
    }
    if (n == "TrimCurve"sv) {
        size_t i = 0;
        std::vector<int> ncurves = intArrayArg(req, &i), order = intArrayArg(req, &i);
        std::vector<float> knot = arrayArg(req, &i), min = arrayArg(req, &i),
                           max = arrayArg(req, &i);
        std::vector<int> count = intArrayArg(req, &i);
        std::vector<float> u = arrayArg(req, &i), v = arrayArg(req, &i), w = arrayArg(req, &i);
        for (const std::vector<float> *a : {&knot, &min, &max, &u, &v, &w})
            for (float x : *a)
                if (!std::isfinite(x))
                    throw RibError(req.where, "TrimCurve: values must be finite");
        mutableAttributes().trim = std::make_shared<TrimRegion>(
            TrimRegion::fromCurves(ncurves, order, knot, min, max, count, u, v, w, req.where));
        return true;
    }
    if (n == "PatchMesh"sv) {
        size_t i = 0;
        std::string type = stringArg(req, &i);
        int nu = wholeNumber(req, numberArgs(req, &i, 1)[0], 1, 1e7, "nu");
        std::string uwrap = stringArg(req, &i);
        int nv = wholeNumber(req, numberArgs(req, &i, 1)[0], 1, 1e7, "nv");
        std::string vwrap = stringArg(req, &i);
        ParamList p = parseParamList(req, i, declarations_);
        addShapes(req, buildPatchMesh(type, nu, uwrap, nv, vwrap, p, *attributes_, req.where,
                                      diagnostics_));
        return true;
    }
    if (n == "Polygon"sv) {
        ParamList p = parseParamList(req, 0, declarations_);
        size_t count = pointCount(p, req);
        if (count < 3) throw RibError(req.where, "Polygon needs at least 3 points");
        std::vector<int> loop(count);
        for (size_t k = 0; k < count; ++k) loop[k] = int(k);
        addShapes(req, buildPolygons({{loop}}, p, req.where, diagnostics_));
        return true;
    }
    if (n == "GeneralPolygon"sv) {
        size_t i = 0;
        auto nverts = checkCounts(req, intArrayArg(req, &i), 3, "vertices per loop");
        ParamList p = parseParamList(req, i, declarations_);
        if (nverts.empty()) throw RibError(req.where, "GeneralPolygon has no loops");
        if (pointCount(p, req) != sum(nverts))
            throw RibError(req.where, "GeneralPolygon: \"P\" has " +
                                          std::to_string(pointCount(p, req)) +
                                          " points, the loops " + std::to_string(sum(nverts)));
        std::vector<std::vector<int>> loops;
        int next = 0;
        for (int c : nverts) {
            std::vector<int> loop;
            for (int k = 0; k < c; ++k) loop.push_back(next++);
            loops.push_back(loop);
        }
        addShapes(req, buildPolygons({loops}, p, req.where, diagnostics_));
        return true;
    }
    if (n == "PointsPolygons"sv || n == "PointsGeneralPolygons"sv) {
        size_t i = 0;
        bool general = n == "PointsGeneralPolygons"sv;
        std::vector<int> nloops;
        if (general) nloops = checkCounts(req, intArrayArg(req, &i), 1, "loops per polygon");
        auto nverts = checkCounts(req, intArrayArg(req, &i), 3, "vertices per loop");
        auto verts = intArrayArg(req, &i);
        ParamList p = parseParamList(req, i, declarations_);
        if (!general) nloops.assign(nverts.size(), 1);
        if (sum(nloops) != nverts.size())
            throw RibError(req.where, n + ": " + std::to_string(sum(nloops)) + " loops declared, " +
                                          std::to_string(nverts.size()) + " vertex counts given");
        if (sum(nverts) != verts.size())
            throw RibError(req.where, n + ": vertex counts add up to " +
                                          std::to_string(sum(nverts)) + ", but " +
                                          std::to_string(verts.size()) + " indices are given");
        std::vector<std::vector<std::vector<int>>> polys;
        size_t loopIndex = 0, vi = 0;
        for (int nl : nloops) {
            std::vector<std::vector<int>> loops;
            for (int l = 0; l < nl; ++l) {
                std::vector<int> loop(verts.begin() + vi, verts.begin() + vi + nverts[loopIndex]);
                vi += size_t(nverts[loopIndex++]);
                loops.push_back(loop);
            }
            polys.push_back(loops);
        }
        addShapes(req, buildPolygons(polys, p, req.where, diagnostics_));
        return true;
    }
    if (n == "SubdivisionMesh"sv) {
        size_t i = 0;
        SubdivisionInput in;
        in.scheme = stringArg(req, &i);
        in.nverts = intArrayArg(req, &i);
        in.verts = intArrayArg(req, &i);
        // Optional tags: four arrays (names, counts, integers, floats) before the parameters.
        if (i < req.args.size() &&
            (req.args[i].kind == RibValue::StringArray ||
             (req.args[i].kind == RibValue::NumberArray && req.args[i].numbers.empty()))) {
            in.tags = req.args[i].strings;
            ++i;
            in.nargs = intArrayArg(req, &i);
            in.intargs = intArrayArg(req, &i);
            in.floatargs = arrayArg(req, &i);
        }
        ParamList p = parseParamList(req, i, declarations_);
        addShapes(req, buildSubdivisionMesh(in, p, req.where, diagnostics_));
        return true;
    }
    return false;
}

bool RiContext::handleTextures(const Request &req) {
    const std::string &n = req.name;
    // The conversion runs as a job, after the frames before it have written their images.
    auto make = [&](TextureKind kind, const std::string &in, const std::string &out,
                    const std::string &swrap, const std::string &twrap) {
        std::vector<std::string> dirs = searchPath("texture");
        Diagnostics *diagnostics = &diagnostics_;
        SourceLocation where = req.where;
        std::string request = n;
        auto job = [=] {
            std::string src = in;
            std::error_code ec;
            if (!std::filesystem::exists(src, ec))
                for (const std::string &dir : dirs)
                    if (std::filesystem::exists(std::filesystem::path(dir) / in, ec))
                        src = (std::filesystem::path(dir) / in).string();
            // A device such as /dev/zero would be read forever.
            if (std::filesystem::exists(src, ec) && !std::filesystem::is_regular_file(src, ec)) {
                diagnostics->warning(
                    where, request + ": \"" + src + "\" is not a regular file; nothing is made");
                return;
            }
            // Whatever the name (.tex, .shad, .env), the texture is a tiled, mipmapped TIFF.
            std::string error =
                makeTextureFile(kind, src, out, swrap.empty() ? "" : swrap + "," + twrap);
            if (!error.empty())
                diagnostics->warning(
                    where, request + ": cannot make \"" + out + "\" from \"" + in + "\": " + error);
        };
        if (onJob_) onJob_(Job{nullptr, job, out});
    };
    if (n == "MakeTexture"sv) {
        size_t i = 0;
        std::string in = stringArg(req, &i), out = stringArg(req, &i);
        std::string swrap = stringArg(req, &i), twrap = stringArg(req, &i);
        stringArg(req, &i);  // filter: OIIO's own resampling filter is used
        numberArgs(req, &i, 2);
        parseParamList(req, i, declarations_);
        make(TextureKind::Texture, in, out, swrap, twrap);
        return true;
    }
    if (n == "MakeLatLongEnvironment"sv) {
        size_t i = 0;
        std::string in = stringArg(req, &i), out = stringArg(req, &i);
        make(TextureKind::LatLong, in, out, "periodic", "clamp");
        return true;
    }
    if (n == "MakeShadow"sv) {
        size_t i = 0;
        std::string in = stringArg(req, &i), out = stringArg(req, &i);
        parseParamList(req, i, declarations_);
        make(TextureKind::Shadow, in, out, "", "");
        return true;
    }
    if (n == "MakeCubeFaceEnvironment"sv) {
        size_t i = 0;
        std::array<std::string, 6> faces;
        for (std::string &f : faces) f = stringArg(req, &i);
        std::string out = stringArg(req, &i);
        float fov = numberArgs(req, &i, 1)[0];
        if (!(fov > 0 && fov < 180)) throw RibError(req.where, n + ": fov must lie in (0, 180)");
        Diagnostics *diagnostics = &diagnostics_;
        SourceLocation where = req.where;
        // Filter name and widths follow; OIIO's mipmapping does the filtering.
        if (onJob_)
            onJob_(
                Job{nullptr,
                    [=] { makeCubeFaceEnvironment(faces.data(), out, fov, *diagnostics, where); },
                    out});
        return true;
    }
    return false;
}

}  // namespace penumbra
