// Bound, cull, split and dice: primitives to pieces to grids.
#pragma once

#include <atomic>
#include <functional>
#include <vector>

#include "renderer/dicing/grid.h"
#include "renderer/dicing/piece.h"
#include "renderer/scene/camera.h"
#include "renderer/scene/view.h"
#include "renderer/util/diagnostics.h"

namespace penumbra {

struct DiceSettings {
    int gridSize = 256;  // micropolygons per grid at most
    int maxEdge = 16;    // segments per grid edge at most
    int eyeSplits = 48;  // splits of a piece that straddles the eye plane before it is dropped
    // Splits halve parameters down to what a float resolves (canSplit), up to 2^-126 near 0;
    // past these a piece is dropped with a warning.
    int maxDepth = 320;
    int maxPieces = 1 << 22;               // pieces looked at per primitive
    size_t pieceBudget = size_t(1) << 21;  // pieces kept per frame (the memory limit's share)
    float marginX = 1, marginY = 1;        // raster margin added to the screen (filter radius)
    bool motion = false;                   // the shutter is open: moving primitives blur
    // Depth only (a light's map): nothing is shaded, so blur coarsens across the motion too.
    bool depthOnly = false;
};

class Dicer {
  public:
    Dicer(const Camera &camera, const DiceSettings &settings, Diagnostics &diagnostics)
        : camera_(camera), settings_(settings), diagnostics_(diagnostics) {}
    enum class Verdict { Cull, EyeSplit, Split, Dice };
    // A piece bounded and classified, not split yet.
    struct Bounded {
        Piece piece;
        Verdict verdict = Verdict::Cull;  // Cull: nothing of it can be seen
        bool visible() const { return verdict != Verdict::Cull; }
        // Everywhere while it has no raster bound (it reaches the eye plane).
        Bounds2f rasterBound() const {
            bool everywhere = verdict == Verdict::EyeSplit || piece.crossesEye;
            return everywhere ? Bounds2f{Vec2(-1e30f), Vec2(1e30f)} : piece.rasterBound;
        }
    };
    // The whole primitive as one piece: where it can reach before any split is paid for.
    Bounded root(const ViewPrimitive &prim) const;
    // Splits depth first until every surviving piece can be diced; appends those to `out`.
    void split(const Bounded &from, std::vector<Piece> &out) const;
    // The same, but stops at the pieces still to split that `coarse` accepts. Splitting each of
    // them in turn gives the pieces, in the order, that split() gives at once.
    void split(const Bounded &from, const std::function<bool(const Piece &)> &coarse,
               std::vector<Bounded> &out) const;
    // Positions per key and parameters of one piece's vertices.
    Grid dice(const Piece &piece) const;

  private:
    Verdict classify(Piece &piece) const;
    bool bound(Piece &piece) const;
    bool inFrustum(const Bounds3f &cameraBox) const;
    bool userBoundVisible(const ViewPrimitive &prim) const;
    Verdict clipHomogeneous(Piece &piece, int n, const Vec2 *uv) const;
    void finalizeEdge(const ViewPrimitive &prim, Edge &edge) const;
    struct LineRates {
        int geometric, shading;  // segments for the outline, and (coarser when blurred) shading
    };
    LineRates lineRates(const ViewPrimitive &prim, Vec2 a, Vec2 b) const;
    bool isOutline(const ViewPrimitive &prim, int key, Vec2 a, Vec2 b, const Vec2 *uv) const;
    int lineRate(const ViewPrimitive &prim, Vec2 a, Vec2 b) const;
    void splitPiece(const Piece &piece, bool alongU, Piece children[2]) const;
    static bool canSplit(const Piece &piece, bool alongU);
    RibError overBudget(const ViewPrimitive &prim) const;
    void forceFinal(Piece &piece) const;
    template <typename Final, typename Coarse>
    void splitDepthFirst(const Bounded &from, Final final, Coarse coarse) const;

    const Camera &camera_;
    DiceSettings settings_;
    Diagnostics &diagnostics_;
};

}  // namespace penumbra
