#include "renderer/dicing/dicer.h"

#include <cmath>
#include <limits>

namespace penumbra {

namespace {

constexpr int BoundSamples = 8;  // 9x9 points per piece for bounds
constexpr int EdgeSamples = 8;

// The depth below which projection is not trusted: half the near plane, or a small absolute.
float eyeEpsilon(const Camera &c) { return std::max(c.nearClip * 0.5f, 1e-7f); }

// Widens the piece's depth change along u and along v to that of an S x S grid of samples
// (u fastest) whose depths `depth` gives: the eye split halves the larger.
template <typename Depth>
void widenDepthSpans(Piece &piece, int S, Depth depth) {
    for (int j = 0; j < S; ++j) {
        float lo = Infinity, hi = -Infinity, lo2 = Infinity, hi2 = -Infinity;
        for (int i = 0; i < S; ++i) {
            lo = std::min(lo, depth(j * S + i)), hi = std::max(hi, depth(j * S + i));
            lo2 = std::min(lo2, depth(i * S + j)), hi2 = std::max(hi2, depth(i * S + j));
        }
        piece.depthSpanU = std::max(piece.depthSpanU, hi - lo);
        piece.depthSpanV = std::max(piece.depthSpanV, hi2 - lo2);
    }
}

}  // namespace

// For a projective transform, where w can reach 0 and positions infinity: culls in clip space
// (before the division, where the surface stays finite) and keeps the part where w > 0.
// Returns Cull, Dice when the piece lies where w > 0 throughout (bound it as usual), or
// EyeSplit (with its spans of w) when it reaches w <= 0 there.
Dicer::Verdict Dicer::clipHomogeneous(Piece &piece, int n, const Vec2 *uv) const {
    const ViewPrimitive &prim = *piece.primitive;
    // The view as half-spaces a.(X, Y, Z, W) >= 0: w > 0, near, far and the four sides
    // (widened by the filter margin and the lens).
    float mx = settings_.marginX / camera_.rasterPerScreenX() / camera_.screenScale;
    float my = settings_.marginY / camera_.rasterPerScreenY() / camera_.screenScale;
    float L = camera_.screenWindow[0] / camera_.screenScale - mx;
    float R = camera_.screenWindow[1] / camera_.screenScale + mx;
    float B = camera_.screenWindow[2] / camera_.screenScale - my;
    float T = camera_.screenWindow[3] / camera_.screenScale + my;
    std::vector<Vec4> planes = {
        {0, 0, 0, 1}, {0, 0, 1, -camera_.nearClip}, {0, 0, -1, camera_.farClip}};
    if (camera_.projection == ProjectionKind::Orthographic) {
        planes.insert(planes.end(), {{1, 0, 0, -L}, {-1, 0, 0, R}, {0, 1, 0, -B}, {0, -1, 0, T}});
    } else {
        float lens = camera_.lensRadius, slope = lens / camera_.focalDistance;
        planes.insert(planes.end(), {{1, 0, -(L - slope), lens},
                                     {-1, 0, R + slope, lens},
                                     {0, 1, -(B - slope), lens},
                                     {0, -1, T + slope, lens}});
    }
    constexpr int S = BoundSamples + 1;
    std::vector<Vec4> P(size_t(n) * prim.times.size());
    for (size_t key = 0; key < prim.times.size(); ++key)
        prim.homogeneousPositions(int(key), n, uv, &P[key * n]);
    // Samples bound the surface up to the bulge between them (second differences, as below).
    Vec4 pad(0.0f);
    for (size_t key = 0; key < prim.times.size(); ++key)
        for (int j = 0; j < S; ++j)
            for (int i = 0; i < S; ++i) {
                const Vec4 *K = &P[key * n];
                if (i > 0 && i + 1 < S)
                    pad += glm::abs(K[j * S + i - 1] - 2.0f * K[j * S + i] + K[j * S + i + 1]);
                if (j > 0 && j + 1 < S)
                    pad += glm::abs(K[(j - 1) * S + i] - 2.0f * K[j * S + i] + K[(j + 1) * S + i]);
            }
    for (const Vec4 &a : planes) {
        float slack = glm::dot(glm::abs(a), pad), most = -Infinity;
        for (const Vec4 &p : P) most = std::max(most, glm::dot(a, p));
        if (most + slack < 0) return Verdict::Cull;
    }
    float wmin = Infinity, scale = 0;
    for (const Vec4 &p : P) {
        wmin = std::min(wmin, p.w);
        scale = std::max({scale, std::abs(p.x), std::abs(p.y), std::abs(p.z), std::abs(p.w)});
    }
    if (wmin - pad.w > 1e-6f * scale) return Verdict::Dice;
    piece.depthSpanU = piece.depthSpanV = 0;
    widenDepthSpans(piece, S, [&](int k) { return P[k].w; });
    return Verdict::EyeSplit;
}

bool Dicer::inFrustum(const Bounds3f &box) const {
    return camera_.mayReach(box, settings_.marginX, settings_.marginY);
}

bool Dicer::bound(Piece &piece) const {
    const ViewPrimitive &prim = *piece.primitive;
    Vec2 uv[(BoundSamples + 1) * (BoundSamples + 1)];
    int n = 0;
    for (int j = 0; j <= BoundSamples; ++j)
        for (int i = 0; i <= BoundSamples; ++i)
            uv[n++] = piece.param(float(i) / BoundSamples, float(j) / BoundSamples);
    piece.reachesInfinity = false;
    if (prim.projective) {
        Verdict v = clipHomogeneous(piece, n, uv);
        if (v == Verdict::Cull) return false;
        if (v == Verdict::EyeSplit) {
            piece.reachesInfinity = true;  // no bound in camera space: split it first
            piece.minZ = -Infinity;
            piece.crossesEye = false;
            return true;
        }
    }
    constexpr int S = BoundSamples + 1;
    Vec3 P[S * S];
    Bounds3f box;
    // The least, over keys, of each key's nearest depth: is the piece wholly in front at some key?
    float frontMost = -Infinity, worst = Infinity;
    // Curved surfaces bulge between samples; flat ones do not. The bulge is bounded per axis by
    // the samples' second differences: a bilinear fit between samples h apart errs by at most
    // h^2 |P''| / 8 per direction, and a second difference is h^2 P''. Per axis and per key, so
    // neither a spike sideways nor the path of a motion widens the depth range.
    const bool curved = !prim.primitive->shapes[0]->isPlanar();
    Vec3 pad(0.0f);
    piece.depthSpanU = piece.depthSpanV = 0;
    for (size_t key = 0; key < prim.times.size(); ++key) {
        prim.positions(int(key), n, uv, P);
        float minZ = Infinity;
        for (int i = 0; i < n; ++i) {
            box.extend(P[i]);
            minZ = std::min(minZ, P[i].z);
        }
        Vec3 du(0.0f), dv(0.0f);
        for (int j = 0; j < S; ++j)
            for (int i = 0; i < S; ++i) {
                const Vec3 &p = P[j * S + i];
                if (curved && i > 0 && i + 1 < S)
                    du = glm::max(du, glm::abs(P[j * S + i - 1] - 2.0f * p + P[j * S + i + 1]));
                if (curved && j > 0 && j + 1 < S)
                    dv = glm::max(dv, glm::abs(P[(j - 1) * S + i] - 2.0f * p + P[(j + 1) * S + i]));
            }
        Vec3 keyPad = du + dv;
        pad = glm::max(pad, keyPad);
        frontMost = std::max(frontMost, minZ - keyPad.z);
        worst = std::min(worst, minZ - keyPad.z);
        widenDepthSpans(piece, S, [&](int k) { return P[k].z; });
    }
    if (!isFinite(box.lo) || !isFinite(box.hi) || !isFinite(pad)) return false;
    box.lo -= pad;
    box.hi += pad;
    piece.frontMostZ = frontMost;
    piece.crossesEye =
        prim.isMoving() && worst < eyeEpsilon(camera_) && piece.frontMostZ >= eyeEpsilon(camera_);
    piece.minZ = box.lo.z;
    piece.maxZ = box.hi.z;
    if (!inFrustum(box)) return false;
    if (piece.crossesEye) {
        // In front at some key, behind the eye at another: reaches anywhere on the screen.
        piece.rasterBound = Bounds2f{Vec2(-1e30f), Vec2(1e30f)};
        return true;
    }
    if (box.lo.z < eyeEpsilon(camera_) && camera_.projection == ProjectionKind::Perspective)
        return true;  // straddles the eye plane: no raster bound yet

    Bounds2f r;
    for (int c = 0; c < 8; ++c) {
        Vec3 p((c & 1) ? box.hi.x : box.lo.x, (c & 2) ? box.hi.y : box.lo.y,
               (c & 4) ? box.hi.z : box.lo.z);
        Vec3 q = camera_.rasterFromCamera(p);
        r.extend(Vec2(q.x, q.y));
    }
    if (camera_.depthOfField) {
        float cx = std::max(std::abs(camera_.cocRadiusX(box.lo.z)),
                            std::abs(camera_.cocRadiusX(box.hi.z)));
        float cy = std::max(std::abs(camera_.cocRadiusY(box.lo.z)),
                            std::abs(camera_.cocRadiusY(box.hi.z)));
        r.lo -= Vec2(cx, cy);
        r.hi += Vec2(cx, cy);
    }
    piece.rasterBound = r;
    Bounds2f screen{Vec2(camera_.crop.x0 - settings_.marginX, camera_.crop.y0 - settings_.marginY),
                    Vec2(camera_.crop.x1 + settings_.marginX, camera_.crop.y1 + settings_.marginY)};
    return r.overlaps(screen);
}

// Segments for the straight parameter line a-b, for its geometry and for its shading: its
// raster length (the longest over the keys where it is in front) over the micropolygon edge
// length sqrt(ShadingRate). Where the line is blurred (defocus, motion) shading coarsens with
// the blur; the geometry coarsens only as far as its outline stays within a tenth of a pixel
// of the surface, so a blurred silhouette keeps its area. A function of the line alone, so the
// pieces on both sides of an edge dice it alike. Both -1 when a point lies behind the eye
// epsilon (no rate can be trusted there).
Dicer::LineRates Dicer::lineRates(const ViewPrimitive &prim, Vec2 a, Vec2 b) const {
    Vec2 uv[EdgeSamples + 1];
    for (int i = 0; i <= EdgeSamples; ++i) uv[i] = a + (b - a) * (float(i) / EdgeSamples);
    uv[EdgeSamples] = b;
    Vec3 P[EdgeSamples + 1];
    float eps = eyeEpsilon(camera_);
    bool perspective = camera_.projection == ProjectionKind::Perspective;
    // The longest raster length over the keys where the whole line is in front of the eye (one
    // key when static): still a function of the line alone. A moving line that passes behind
    // the eye keeps its full rate, so what reaches the near plane stays finely diced.
    int measured = 0;
    bool passesEye = false;
    float length = 0;
    Vec3 r0[EdgeSamples + 1] = {};
    int longestKey = 0;
    for (size_t k = 0; k < prim.times.size(); ++k) {
        prim.positions(int(k), EdgeSamples + 1, uv, P);
        bool front = true;
        for (int i = 0; i <= EdgeSamples && front; ++i) front = !perspective || P[i].z >= eps;
        if (!front) {
            passesEye = true;
            continue;
        }
        Vec3 r[EdgeSamples + 1];
        float l = 0;
        for (int i = 0; i <= EdgeSamples; ++i) {
            r[i] = camera_.rasterFromCamera(P[i]);
            if (i > 0) l += glm::length(Vec2(r[i] - r[i - 1]));
        }
        if (measured == 0 || l > length) {
            length = l;
            std::copy(r, r + EdgeSamples + 1, r0);
            longestKey = int(k);
        }
        ++measured;
    }
    if (measured == 0) return {-1, -1};
    // Blur in pixels at the least blurred point of the line: circle of confusion, motion path.
    const Attributes &attr = prim.attributes();
    float blur = Infinity;
    bool blurred = false;
    if (camera_.depthOfField && attr.focusFactor > 0) {
        blurred = true;
        for (int i = 0; i <= EdgeSamples; ++i)
            blur = std::min(blur, attr.focusFactor * 2 * std::abs(camera_.cocRadiusX(P[i].z)));
    }
    if (settings_.motion && prim.isMoving() && attr.motionFactor > 0 && !passesEye) {
        // Motion blurs along its path only: what counts for this line is the travel along the
        // line's own direction (a line across the motion keeps its shading rate).
        Vec2 along[EdgeSamples + 1];
        for (int i = 0; i <= EdgeSamples; ++i) {
            Vec2 d = Vec2(r0[std::min(i + 1, EdgeSamples)] - r0[std::max(i - 1, 0)]);
            float l = glm::length(d);
            along[i] = l > 0 ? d / l : Vec2(0.0f);
        }
        float travel[EdgeSamples + 1] = {};
        Vec3 prev[EdgeSamples + 1], cur[EdgeSamples + 1];
        prim.positions(0, EdgeSamples + 1, uv, P);
        for (int i = 0; i <= EdgeSamples; ++i) prev[i] = camera_.rasterFromCamera(P[i]);
        for (size_t key = 1; key < prim.times.size(); ++key) {
            prim.positions(int(key), EdgeSamples + 1, uv, P);
            for (int i = 0; i <= EdgeSamples; ++i) {
                cur[i] = camera_.rasterFromCamera(P[i]);
                Vec2 step(cur[i] - prev[i]);
                travel[i] +=
                    settings_.depthOnly ? glm::length(step) : std::abs(glm::dot(step, along[i]));
                prev[i] = cur[i];
            }
        }
        float m = Infinity;
        for (float t : travel) m = std::min(m, attr.motionFactor * t);
        blur = blurred ? std::max(blur, m) : m;
        blurred = true;
    }
    // Up to 4 pixels of blur keep the shading rate; beyond, micropolygons grow with the blur.
    float coarsen = blurred && std::isfinite(blur) ? std::max(1.0f, blur / 4) : 1.0f;
    float rate = std::sqrt(std::max(attr.shadingRate, 1e-4f));
    double full = std::ceil(double(length) / rate);
    if (!std::isfinite(full)) return {-1, -1};
    double shading = std::ceil(double(length) / (rate * coarsen)), geometric = shading;
    if (coarsen > 1) {
        // The outline's segments: each turns by at most 0.1 radians, so a polygon keeps all
        // but 0.2% of a curved shape's area at any size (a circle loses theta^2 / 6), and
        // strays at most a quarter pixel from the curve (n segments of a line whose samples
        // bend by d2 per step deviate by about 8 d2 / n^2).
        float turning = 0, bend = 0;
        for (int i = 1; i < EdgeSamples; ++i) {
            Vec2 d0 = Vec2(r0[i] - r0[i - 1]), d1 = Vec2(r0[i + 1] - r0[i]);
            float l0 = glm::length(d0), l1 = glm::length(d1);
            if (l0 > 0 && l1 > 0)
                turning += std::acos(std::clamp(glm::dot(d0, d1) / (l0 * l1), -1.0f, 1.0f));
            bend = std::max(bend, glm::length(d1 - d0));
        }
        double outline = std::max(std::ceil(turning / (settings_.depthOnly ? 0.3 : 0.1)),
                                  std::ceil(std::sqrt(8 * bend / 0.25)));
        // Only an outline needs them: a line on the surface's own boundary, or one where it
        // turns edge-on to the view (a silhouette). Elsewhere neighbours share the chords.
        if (outline > shading && isOutline(prim, longestKey, a, b, uv))
            geometric = std::min(full, outline);
    }
    return {int(std::clamp(geometric, 1.0, 1e8)), int(std::clamp(shading, 1.0, 1e8))};
}

// Whether the line a-b (samples uv) may be part of what the surface shows as its outline at
// key k: on the boundary of its parameters, or where the surface turns edge-on to the view
// somewhere along it (its normal nearly across the line of sight, or flipping side).
bool Dicer::isOutline(const ViewPrimitive &prim, int key, Vec2 a, Vec2 b, const Vec2 *uv) const {
    auto boundary = [](float p, float q) { return p == q && (p == 0 || p == 1); };
    if (boundary(a.x, b.x) || boundary(a.y, b.y)) return true;
    constexpr float Step = 1e-3f;
    Vec2 q[3 * (EdgeSamples + 1)];
    for (int i = 0; i <= EdgeSamples; ++i) {
        Vec2 p = uv[i];
        q[3 * i] = p;
        q[3 * i + 1] = Vec2(p.x + (p.x + Step <= 1 ? Step : -Step), p.y);
        q[3 * i + 2] = Vec2(p.x, p.y + (p.y + Step <= 1 ? Step : -Step));
    }
    Vec3 P[3 * (EdgeSamples + 1)];
    prim.positions(key, 3 * (EdgeSamples + 1), q, P);
    int sign = 0;
    bool perspective = camera_.projection == ProjectionKind::Perspective;
    for (int i = 0; i <= EdgeSamples; ++i) {
        // (Steps taken backwards at the far end of a parameter count backwards.)
        Vec3 du = (P[3 * i + 1] - P[3 * i]) * (q[3 * i + 1].x > q[3 * i].x ? 1.0f : -1.0f);
        Vec3 dv = (P[3 * i + 2] - P[3 * i]) * (q[3 * i + 2].y > q[3 * i].y ? 1.0f : -1.0f);
        Vec3 n = glm::cross(du, dv);
        Vec3 view = perspective ? -P[3 * i] : Vec3(0, 0, -1);
        float ln = glm::length(n), lview = glm::length(view);
        if (!(ln > 0 && lview > 0)) continue;  // a pole: its neighbours decide
        float s = glm::dot(n, view) / (ln * lview);
        if (std::abs(s) < 0.25f) return true;
        int here = s > 0 ? 1 : -1;
        if (sign != 0 && here != sign) return true;
        sign = here;
    }
    return false;
}

int Dicer::lineRate(const ViewPrimitive &prim, Vec2 a, Vec2 b) const {
    return lineRates(prim, a, b).geometric;
}

void Dicer::finalizeEdge(const ViewPrimitive &prim, Edge &edge) const {
    if (edge.isFinal) return;
    int rate = lineRate(prim, edge.a, edge.b);
    if (rate > 0 && rate <= settings_.maxEdge) {
        edge.isFinal = true;
        edge.fa = edge.a;
        edge.fb = edge.b;
        edge.T = rate;
        edge.k0 = 0;
        edge.k1 = rate;
    } else {
        edge.estimate = rate < 0 ? 1 << 20 : rate;
    }
}

Dicer::Verdict Dicer::classify(Piece &piece) const {
    if (!bound(piece)) return Verdict::Cull;
    const ViewPrimitive &prim = *piece.primitive;
    // Every piece settles its edges, even one that eye-splits, so neighbours split them alike.
    for (Edge &e : piece.edge) finalizeEdge(prim, e);
    // Eye-split only what cannot be projected at any key; a piece in front at some key and
    // behind at another is clipped per sample by the hider.
    bool projectable = (camera_.projection != ProjectionKind::Perspective ||
                        piece.minZ >= eyeEpsilon(camera_) || piece.crossesEye) &&
                       !piece.reachesInfinity;
    if (!projectable) return Verdict::EyeSplit;
    piece.centreU = piece.centreV = 0;
    for (const Edge &e : piece.edge)
        if (!e.isFinal) return Verdict::Split;
    // The interior can be larger than the edges show (a bulge): check the centre lines too.
    int cu = lineRate(prim, piece.param(0, 0.5f), piece.param(1, 0.5f));
    int cv = lineRate(prim, piece.param(0.5f, 0), piece.param(0.5f, 1));
    piece.centreU = cu < 0 ? 1 << 20 : cu;
    piece.centreV = cv < 0 ? 1 << 20 : cv;
    if (cu < 0 || cv < 0 || cu > settings_.maxEdge || cv > settings_.maxEdge) return Verdict::Split;
    int nu = std::max({piece.edge[Bottom].rate(), piece.edge[Top].rate(), cu, 1});
    int nv = std::max({piece.edge[Left].rate(), piece.edge[Right].rate(), cv, 1});
    return nu * nv <= settings_.gridSize ? Verdict::Dice : Verdict::Split;
}

// Split point on an edge: a vertex of a final edge (so the neighbour's vertices stay), or the
// midpoint of one that is not final yet. Returns the two halves. A final edge of one segment
// has no inner vertex: the split line ends at whichever end lies nearer `across` (the split
// point on the opposite edge), so that repeated splits cut both of the piece's far corners
// instead of always returning to one of them and never shrinking the piece.
static Vec2 splitEdge(const Edge &e, Edge *first, Edge *second, const Vec2 *across = nullptr) {
    *first = e;
    *second = e;
    Vec2 p;
    if (e.isFinal) {
        int k = e.segments() / 2;
        if (e.segments() == 1 && across &&
            glm::length(e.vertex(1) - *across) < glm::length(e.vertex(0) - *across))
            k = 1;
        p = e.vertex(k);
        first->k1 = e.k0 + k;
        second->k0 = e.k0 + k;
    } else {
        p = (e.a + e.b) * 0.5f;
        first->estimate = second->estimate = 0;
    }
    first->b = p;
    second->a = p;
    return p;
}

void Dicer::splitPiece(const Piece &piece, bool alongU, Piece children[2]) const {
    for (int c = 0; c < 2; ++c) {
        children[c] = piece;
        children[c].depth = piece.depth + 1;
    }
    Edge middle;
    if (alongU) {  // a new line from the bottom edge to the top edge
        Edge b0, b1, t0, t1;
        Vec2 pb, pt;
        if (piece.edge[Bottom].isFinal && piece.edge[Bottom].segments() == 1) {
            pt = splitEdge(piece.edge[Top], &t0, &t1);
            pb = splitEdge(piece.edge[Bottom], &b0, &b1, &pt);
        } else {
            pb = splitEdge(piece.edge[Bottom], &b0, &b1);
            pt = splitEdge(piece.edge[Top], &t0, &t1, &pb);
        }
        middle.a = pb;
        middle.b = pt;
        Piece &l = children[0], &r = children[1];
        l.corner[1] = pb, l.corner[3] = pt;
        l.edge[Bottom] = b0, l.edge[Top] = t0, l.edge[Right] = middle;
        r.corner[0] = pb, r.corner[2] = pt;
        r.edge[Bottom] = b1, r.edge[Top] = t1, r.edge[Left] = middle;
    } else {  // a new line from the left edge to the right edge
        Edge l0, l1, r0, r1;
        Vec2 pl, pr;
        if (piece.edge[Left].isFinal && piece.edge[Left].segments() == 1) {
            pr = splitEdge(piece.edge[Right], &r0, &r1);
            pl = splitEdge(piece.edge[Left], &l0, &l1, &pr);
        } else {
            pl = splitEdge(piece.edge[Left], &l0, &l1);
            pr = splitEdge(piece.edge[Right], &r0, &r1, &pl);
        }
        middle.a = pl;
        middle.b = pr;
        Piece &lo = children[0], &hi = children[1];
        lo.corner[2] = pl, lo.corner[3] = pr;
        lo.edge[Left] = l0, lo.edge[Right] = r0, lo.edge[Top] = middle;
        hi.corner[0] = pl, hi.corner[1] = pr;
        hi.edge[Left] = l1, hi.edge[Right] = r1, hi.edge[Bottom] = middle;
    }
}

RibError Dicer::overBudget(const ViewPrimitive &prim) const {
    return RibError(prim.primitive->where,
                    "the frame dices into more than " + std::to_string(settings_.pieceBudget) +
                        " grids here (ShadingRate " + formatNumber(prim.attributes().shadingRate) +
                        "), over what the memory limit allows (Option \"limits\" \"memory\")");
}

// Whether cutting the piece across its u (or v) edges divides at least one of them: a final
// edge needs two segments to split at a vertex, any other an extent that a float halves with
// room to spare (64 steps of the parameters' magnitude).
bool Dicer::canSplit(const Piece &piece, bool alongU) {
    auto divides = [](const Edge &e) {
        if (e.isFinal) return e.segments() >= 2;
        float extent = std::max(std::abs(e.b.x - e.a.x), std::abs(e.b.y - e.a.y));
        float magnitude =
            std::max({std::abs(e.a.x), std::abs(e.a.y), std::abs(e.b.x), std::abs(e.b.y), 1e-30f});
        return extent > 64 * std::numeric_limits<float>::epsilon() * magnitude;
    };
    return divides(piece.edge[alongU ? Bottom : Left]) || divides(piece.edge[alongU ? Top : Right]);
}

// Makes every edge final at its rate, held to the largest a grid edge may have.
void Dicer::forceFinal(Piece &piece) const {
    for (Edge &e : piece.edge) {
        if (e.isFinal) continue;
        e.isFinal = true;
        e.fa = e.a;
        e.fb = e.b;
        e.T = e.k1 = std::clamp(e.estimate, 1, settings_.maxEdge);
        e.k0 = 0;
    }
}

// The primitive's RI Bound (object space), over its keys in camera space, can reach the image.
bool Dicer::userBoundVisible(const ViewPrimitive &prim) const {
    const Attributes &a = prim.attributes();
    if (!a.hasBound || prim.projective) return true;
    Bounds3f box;
    for (const Mat4 &m : prim.cameraFromObject)
        for (int c = 0; c < 8; ++c)
            box.extend(transformPoint(m, Vec3((c & 1) ? a.bound.hi.x : a.bound.lo.x,
                                              (c & 2) ? a.bound.hi.y : a.bound.lo.y,
                                              (c & 4) ? a.bound.hi.z : a.bound.lo.z)));
    return inFrustum(box);
}

Dicer::Bounded Dicer::root(const ViewPrimitive &prim) const {
    Bounded root;
    if (!userBoundVisible(prim)) return root;
    Piece &piece = root.piece;
    piece.primitive = &prim;
    piece.corner[0] = Vec2(0, 0), piece.corner[1] = Vec2(1, 0);
    piece.corner[2] = Vec2(0, 1), piece.corner[3] = Vec2(1, 1);
    piece.edge[Bottom].a = piece.corner[0], piece.edge[Bottom].b = piece.corner[1];
    piece.edge[Top].a = piece.corner[2], piece.edge[Top].b = piece.corner[3];
    piece.edge[Left].a = piece.corner[0], piece.edge[Left].b = piece.corner[2];
    piece.edge[Right].a = piece.corner[1], piece.edge[Right].b = piece.corner[3];
    root.verdict = classify(piece);
    return root;
}

void Dicer::split(const Bounded &from, std::vector<Piece> &out) const {
    splitDepthFirst(
        from, [&](const Piece &piece) { out.push_back(piece); },
        [](const Piece &, Verdict) { return false; });
}

void Dicer::split(const Bounded &from, const std::function<bool(const Piece &)> &coarse,
                  std::vector<Bounded> &out) const {
    splitDepthFirst(
        from,
        [&](const Piece &piece) {
            out.push_back({piece, Verdict::Dice});
        },
        [&](const Piece &piece, Verdict verdict) {
            if (verdict != Verdict::Split || piece.crossesEye || !coarse(piece)) return false;
            out.push_back({piece, verdict});
            return true;
        });
}

// Depth first, children in order: the pieces come in one order however the work is divided.
// `final` takes each piece that can be diced; `coarse` may take one still to split instead.
template <typename Final, typename Coarse>
void Dicer::splitDepthFirst(const Bounded &from, Final final, Coarse coarse) const {
    if (!from.visible()) return;
    const ViewPrimitive &prim = *from.piece.primitive;
    std::vector<Piece> stack{from.piece};
    bool classified = true;  // `from` is
    int examined = 0;
    size_t finals = 0;
    while (!stack.empty()) {
        Piece piece = stack.back();
        stack.pop_back();
        Verdict verdict = classified ? from.verdict : classify(piece);
        classified = false;
        if (verdict == Verdict::Cull) continue;
        if (verdict == Verdict::Dice) {
            final(piece);
            if (++finals > settings_.pieceBudget) throw overBudget(prim);
            continue;
        }
        if (coarse(piece, verdict)) continue;
        if (piece.depth >= settings_.maxDepth || ++examined > settings_.maxPieces) {
            diagnostics_.warningOnce("splitdepth", prim.primitive->where,
                                     "primitive split too often (degenerate or huge on screen); "
                                     "part of it is not rendered");
            continue;
        }
        bool alongU;
        if (verdict == Verdict::EyeSplit) {
            if (piece.eyeSplits >= settings_.eyeSplits) {
                diagnostics_.warningOnce("eyesplits", prim.primitive->where,
                                         "eye-split limit reached: a piece crossing the eye plane "
                                         "is not rendered (raise Option \"limits\" \"eyesplits\")");
                continue;
            }
            ++piece.eyeSplits;
            // Halve the direction along which depth changes most: the halves move off the eye
            // plane fastest, and a piece cut by the plane along a line keeps O(log) neighbours.
            alongU = piece.depthSpanU >= piece.depthSpanV;
        } else {
            // (A centre line too long for a grid is halved too: edges alone may not show it.)
            int ru = std::max({piece.edge[Bottom].rate(), piece.edge[Top].rate(), piece.centreU});
            int rv = std::max({piece.edge[Left].rate(), piece.edge[Right].rate(), piece.centreV});
            alongU = ru >= rv;
        }
        // Parameters as fine as a float resolves cannot be halved again: split the other way,
        // or, when neither can be, dice what is left as it is (a pathologically huge piece, e.g.
        // a control point at 1e9) or drop what still straddles the eye plane there.
        if (!canSplit(piece, alongU)) alongU = !alongU;
        if (!canSplit(piece, alongU)) {
            if (verdict == Verdict::Split) {
                forceFinal(piece);
                final(piece);
            }
            continue;
        }
        Piece children[2];
        splitPiece(piece, alongU, children);
        // Push in reverse so the stack pops them in order.
        stack.push_back(children[1]);
        stack.push_back(children[0]);
    }
}

}  // namespace penumbra
