#include "renderer/reyes/reyes.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <mutex>

#include <tbb/parallel_for.h>

#include "renderer/dicing/dicer.h"
#include "renderer/render/memory.h"
#include "renderer/reyes/shadegrid.h"
#include "renderer/util/perthread.h"

namespace penumbra {

namespace {

using Clock = std::chrono::steady_clock;

// What a thread's buckets did, summed over threads after the last bucket.
struct ReyesCounters {
    StageNanos dice, shade, hide;
    uint64_t grids = 0, micropolygons = 0, shaded = 0, tests = 0, hits = 0, culled = 0;
    ReyesCounters &operator+=(const ReyesCounters &o) {
        dice += o.dice, shade += o.shade, hide += o.hide;
        grids += o.grids, micropolygons += o.micropolygons, shaded += o.shaded;
        tests += o.tests, hits += o.hits, culled += o.culled;
        return *this;
    }
};

// A piece's grid, diced and shaded by the first bucket that needs it and freed after the last.
struct PieceSlot {
    std::mutex mutex;
    std::shared_ptr<ShadedGrid> grid;
    uint64_t bytes = 0;  // the grid's, while it lives
    bool done = false;
    std::atomic<int> buckets{0};
};

DiceSettings diceSettings(const Options &options, bool depthOnly) {
    DiceSettings dice;
    dice.depthOnly = depthOnly;
    dice.gridSize = options.gridSize;
    dice.maxEdge = std::max(1, int(std::sqrt(double(options.gridSize))));
    dice.eyeSplits = options.eyeSplits;
    dice.marginX = options.filter.xwidth / 2 + 1;
    dice.marginY = options.filter.ywidth / 2 + 1;
    dice.motion = options.motionBlur();
    dice.pieceBudget = pieceBudget(options);
    return dice;
}

class Reyes : public VisibilityMethod {
  public:
    explicit Reyes(const FrameContext &frame)
        : frame_(frame),
          dicer_(frame.camera, diceSettings(frame.options, frame.pass.depthOnly),
                 frame.diagnostics) {
        // Split every primitive into diceable pieces, in parallel, in primitive order.
        const auto &prims = frame.primitives;
        std::vector<std::vector<Piece>> perPrimitive(prims.size());
        std::atomic<size_t> total{0};
        size_t budget = pieceBudget(frame.options);
        tbb::parallel_for(size_t(0), prims.size(), [&](size_t i) {
            auto t0 = Clock::now();
            dicer_.split(prims[i], perPrimitive[i]);
            counters_.local().dice.add(t0, Clock::now());
            if ((total += perPrimitive[i].size()) > budget)
                throw RibError(prims[i].primitive->where,
                               "the frame dices into more than " + std::to_string(budget) +
                                   " grids, over what the memory limit allows (Option "
                                   "\"limits\" \"memory\")");
        });
        for (auto &v : perPrimitive) pieces_.insert(pieces_.end(), v.begin(), v.end());
        bin();
    }

    void renderBucket(const Bucket &bucket, BucketSampler &sampler) override {
        const SampleSet *first = sampler.next();
        Hider hider(frame_.hiding, *first);
        ReyesCounters &count = counters_.local();
        // Adaptive sampling tests the bucket's grids again for every batch: it keeps them.
        std::vector<std::pair<std::shared_ptr<ShadedGrid>, Bounds2f>> kept;
        // Occlusion culling: pieces come nearest first, and one wholly behind the farthest
        // opaque depth the bucket's samples already see is neither diced nor shaded here. Not
        // with adaptive sampling (a later batch's samples could see past that depth) nor for
        // depth filters that need more than the nearest surface.
        const bool cull = !sampler.adaptive() && frame_.hiding.depthFilter == DepthFilter::Min;
        for (int p : bucketPieces_[bucket.index]) {
            if (cull && hidden(pieces_[p], hider)) {
                ++count.culled;
                release(p);
                continue;
            }
            std::shared_ptr<ShadedGrid> grid = shaded(p, count);
            auto t0 = Clock::now();
            if (grid) hider.insert(grid->micro());
            count.hide.add(t0, Clock::now());
            if (grid && sampler.adaptive()) kept.emplace_back(grid, pieces_[p].rasterBound);
            release(p);
        }
        // (At its largest, once every grid is in; it goes with the bucket.)
        const uint64_t hiderBytes = hider.bytes();
        hiderMemory_.add(hiderBytes);
        finish(hider, sampler, count);
        while (const SampleSet *set = sampler.next()) {
            auto t0 = Clock::now();
            Hider more(frame_.hiding, *set);
            Bounds2f active = activeBound(*set);
            for (const auto &[grid, bound] : kept)
                if (overlaps(bound, active)) more.insert(grid->micro());
            count.hide.add(t0, Clock::now());
            finish(more, sampler, count);
        }
        hiderMemory_.remove(hiderBytes);
    }

    void addStats(FrameStats &stats) const override {
        ReyesCounters c = counters_.sum();
        stats.dice += c.dice.seconds();
        stats.shade += c.shade.seconds();
        stats.hide += c.hide.seconds();
        stats.grids += c.grids;
        stats.micropolygons += c.micropolygons;
        stats.shadedPoints += c.shaded;
        stats.sampleTests += c.tests;
        stats.sampleHits += c.hits;
        stats.piecesCulled += c.culled;
        stats.memory.grids = std::max(stats.memory.grids, gridMemory_.peak());
        stats.memory.hiders = std::max(stats.memory.hiders, hiderMemory_.peak());
        size_t pieces =
            heapBytes(pieces_) + heapBytes(bucketPieces_) + pieces_.size() * sizeof(PieceSlot);
        stats.memory.pieces = std::max(stats.memory.pieces, uint64_t(pieces));
    }

  private:
    // Whether the samples inserted so far hide the whole piece.
    static bool hidden(const Piece &piece, Hider &hider) {
        if (piece.crossesEye || piece.reachesInfinity) return false;
        float depth = hider.occlusionDepth(piece.rasterBound);
        // (A relative margin: the piece's depth bound is sampled, with a curvature pad.)
        return !std::isinf(depth) && piece.minZ > depth * (1 + 1e-5f) + 1e-6f;
    }
    // Piece p's grid: diced and shaded by the first bucket that asks (which counts it).
    std::shared_ptr<ShadedGrid> shaded(int p, ReyesCounters &count) {
        PieceSlot &slot = slots_[p];
        std::lock_guard lock(slot.mutex);
        if (!slot.done) {
            auto t0 = Clock::now();
            Grid diced = dicer_.dice(pieces_[p]);
            auto t1 = Clock::now();
            slot.grid =
                std::make_shared<ShadedGrid>(shadeGrid(diced, frame_.camera, frame_.shading));
            count.shade.add(t1, Clock::now());
            count.dice.add(t0, t1);
            slot.bytes = slot.grid->bytes();
            gridMemory_.add(slot.bytes);
            ++count.grids;
            count.micropolygons += uint64_t(diced.nu) * diced.nv;
            // (A blurred grid is shaded on its coarser shading grid.)
            int su = diced.shadeNu > 0 ? std::min(diced.shadeNu, diced.nu) : diced.nu;
            int sv = diced.shadeNv > 0 ? std::min(diced.shadeNv, diced.nv) : diced.nv;
            count.shaded += uint64_t(su + 1) * (sv + 1);
            slot.done = true;
        }
        return slot.grid;
    }
    // The bucket is done with piece p: its grid goes after its last bucket.
    void release(int p) {
        PieceSlot &slot = slots_[p];
        if (--slot.buckets == 0) {
            std::lock_guard lock(slot.mutex);
            slot.grid.reset();
            gridMemory_.remove(slot.bytes);
            slot.bytes = 0;
        }
    }
    static void finish(Hider &hider, BucketSampler &sampler, ReyesCounters &count) {
        auto t0 = Clock::now();
        hider.resolve();
        count.hide.add(t0, Clock::now());
        count.tests += hider.counters().sampleTests;
        count.hits += hider.counters().sampleHits;
        sampler.add(std::move(hider.results()));
    }
    // The raster bound of a batch's pixels, grown by a pixel (a bound touching a pixel's edge).
    static Bounds2f activeBound(const SampleSet &set) {
        Bounds2f b;
        int w = set.rect.width();
        for (size_t p = 0; p < size_t(w) * set.rect.height(); ++p)
            if (set.isActive(p)) {
                Vec2 corner(float(set.rect.x0 + int(p % w)), float(set.rect.y0 + int(p / w)));
                b.extend(corner - Vec2(1.0f));
                b.extend(corner + Vec2(2.0f));
            }
        return b;
    }
    static bool overlaps(const Bounds2f &a, const Bounds2f &b) {
        return a.lo.x <= b.hi.x && b.lo.x <= a.hi.x && a.lo.y <= b.hi.y && b.lo.y <= a.hi.y;
    }

    // Bins pieces to the buckets whose samples they can touch.
    void bin() {
        const Options &o = frame_.options;
        PixelRect crop = frame_.camera.crop;
        int bw = o.bucketX, bh = o.bucketY;
        int bx = (crop.width() + bw - 1) / bw, by = (crop.height() + bh - 1) / bh;
        bucketPieces_.assign(size_t(bx) * by, {});
        slots_.reset(new PieceSlot[pieces_.size()]);
        const PixelRect grow = frame_.film.sampleRect({0, 0, 0, 0});  // the filter margin only
        for (size_t p = 0; p < pieces_.size(); ++p) {
            // Clamped first: a piece that passes behind the eye has an unbounded raster bound.
            Bounds2f r = pieces_[p].rasterBound;
            r.lo = glm::clamp(r.lo, Vec2(-1e8f), Vec2(1e8f));
            r.hi = glm::clamp(r.hi, Vec2(-1e8f), Vec2(1e8f));
            int x0 = int(std::floor(r.lo.x)) + grow.x0 - crop.x0,
                x1 = int(std::floor(r.hi.x)) + grow.x1 - crop.x0;
            int y0 = int(std::floor(r.lo.y)) + grow.y0 - crop.y0,
                y1 = int(std::floor(r.hi.y)) + grow.y1 - crop.y0;
            int cx0 = std::max(0, x0 / bw - (x0 < 0)), cx1 = std::min(bx - 1, x1 / bw);
            int cy0 = std::max(0, y0 / bh - (y0 < 0)), cy1 = std::min(by - 1, y1 / bh);
            if (x1 < 0 || y1 < 0) continue;
            for (int j = std::max(cy0, 0); j <= cy1; ++j)
                for (int i = std::max(cx0, 0); i <= cx1; ++i) {
                    bucketPieces_[size_t(j) * bx + i].push_back(int(p));
                    ++slots_[p].buckets;
                }
        }
        // Nearest first, so that occlusion culling finds the occluders before what they hide
        // (ties in piece order: the same on any thread count).
        if (frame_.hiding.depthFilter == DepthFilter::Min)
            for (std::vector<int> &list : bucketPieces_)
                std::stable_sort(list.begin(), list.end(),
                                 [&](int a, int b) { return pieces_[a].minZ < pieces_[b].minZ; });
    }

    const FrameContext &frame_;
    Dicer dicer_;
    std::vector<Piece> pieces_;
    std::vector<std::vector<int>> bucketPieces_;
    std::unique_ptr<PieceSlot[]> slots_;
    PerThread<ReyesCounters> counters_;
    MemoryGauge gridMemory_, hiderMemory_;
};

}  // namespace

std::unique_ptr<VisibilityMethod> makeReyes(const FrameContext &frame) {
    return std::make_unique<Reyes>(frame);
}

}  // namespace penumbra
