#include "renderer/reyes/reyes.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <mutex>

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include "renderer/dicing/dicer.h"
#include "renderer/render/memory.h"
#include "renderer/reyes/shadegrid.h"
#include "renderer/reyes/splitslot.h"
#include "renderer/util/perthread.h"

namespace penumbra {

namespace {

using Clock = std::chrono::steady_clock;

// What a thread's buckets did, summed over threads after the last bucket.
struct ReyesCounters {
    StageNanos dice, shade, hide;
    uint64_t grids = 0, micropolygons = 0, shaded = 0, tests = 0, hits = 0, culled = 0, clipped = 0;
    ReyesCounters &operator+=(const ReyesCounters &o) {
        dice += o.dice, shade += o.shade, hide += o.hide;
        grids += o.grids, micropolygons += o.micropolygons, shaded += o.shaded;
        tests += o.tests, hits += o.hits, culled += o.culled, clipped += o.clipped;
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

using CoarseSlot = SplitSlot<Piece, PieceSlot>;
using PrimitiveSlot = SplitSlot<Dicer::Bounded, CoarseSlot>;

// A primitive as the frame holds it: bounded whole, and what it splits into.
struct PrimitiveEntry {
    Dicer::Bounded root;
    PrimitiveSlot slot;
};

// A piece that a bucket renders: its primitive, coarse piece and piece, in split order.
struct PieceRef {
    int primitive, coarse, piece;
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
                 frame.diagnostics),
          budget_(pieceBudget(frame.options)) {
        // Bound every primitive whole, in parallel, and bin it to the buckets it can reach; it
        // is split when the first of them comes.
        const auto &prims = frame.primitives;
        const Options &o = frame.options;
        PixelRect crop = frame.camera.crop;
        bucketsX_ = (crop.width() + o.bucketX - 1) / o.bucketX;
        bucketsY_ = (crop.height() + o.bucketY - 1) / o.bucketY;
        // The table is allocated in chunks by the threads, so that its pages (fresh, for a
        // large scene) are first touched in parallel; then each primitive is bounded.
        const size_t n = prims.size();
        chunks_.resize((n + ChunkEntries - 1) / ChunkEntries);
        tbb::parallel_for(size_t(0), chunks_.size(), [&](size_t c) {
            chunks_[c].reset(new PrimitiveEntry[std::min(ChunkEntries, n - c * ChunkEntries)]);
        });
        tbb::parallel_for(size_t(0), n, [&](size_t i) {
            auto t0 = Clock::now();
            PrimitiveEntry &e = entry(i);
            e.root = dicer_.root(prims[i]);
            if (e.root.visible()) e.slot.span = span(grown(e.root.rasterBound()));
            e.slot.buckets = e.slot.span.count();
            counters_.local().dice.add(t0, Clock::now());
        });
        bucketPrims_.assign(size_t(bucketsX_) * bucketsY_, {});
        for (size_t p = 0; p < n; ++p)
            forEachBucket(entry(p).slot.span, [&](int i, int j) {
                bucketPrims_[size_t(j) * bucketsX_ + i].push_back(int(p));
            });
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
        for (PieceRef p : gather(bucket.index, count)) {
            const Piece &piece = this->piece(p);
            if (cull && hidden(piece, hider)) {
                ++count.culled;
                release(p);
                continue;
            }
            std::shared_ptr<ShadedGrid> grid = shaded(p, count);
            auto t0 = Clock::now();
            if (grid) hider.insert(grid->micro());
            count.hide.add(t0, Clock::now());
            if (grid && sampler.adaptive()) kept.emplace_back(grid, piece.rasterBound);
            release(p);
        }
        const int bi = bucket.index % bucketsX_, bj = bucket.index / bucketsX_;
        for (int prim : bucketPrims_[size_t(bucket.index)]) {
            PrimitiveSlot &slot = entry(prim).slot;
            slot.forEachIn(bi, bj, [&](int c) { release(slot.slots[c]); });
            release(slot);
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
        stats.piecesClipped += c.clipped;
        stats.memory.grids = std::max(stats.memory.grids, gridMemory_.peak());
        stats.memory.hiders = std::max(stats.memory.hiders, hiderMemory_.peak());
        uint64_t bins = heapBytes(bucketPrims_) + heapBytes(chunks_) +
                        frame_.primitives.size() * sizeof(PrimitiveEntry);
        stats.memory.pieces = std::max(stats.memory.pieces, bins + pieceMemory_.peak());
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
    std::shared_ptr<ShadedGrid> shaded(PieceRef p, ReyesCounters &count) {
        PieceSlot &slot = pieceSlot(p);
        std::lock_guard lock(slot.mutex);
        if (!slot.done) {
            auto t0 = Clock::now();
            Grid diced = dicer_.dice(piece(p));
            auto t1 = Clock::now();
            slot.grid = std::make_shared<ShadedGrid>(
                shadeGrid(diced, frame_.camera, frame_.shading, shadingPoints_.local()));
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
    void release(PieceRef p) {
        PieceSlot &slot = pieceSlot(p);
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

    PrimitiveEntry &entry(size_t i) { return chunks_[i / ChunkEntries][i % ChunkEntries]; }
    const PrimitiveEntry &entry(size_t i) const {
        return chunks_[i / ChunkEntries][i % ChunkEntries];
    }
    const Piece &piece(PieceRef p) const {
        return entry(p.primitive).slot.slots[p.coarse].children[size_t(p.piece)];
    }
    PieceSlot &pieceSlot(PieceRef p) {
        return entry(p.primitive).slot.slots[p.coarse].slots[p.piece];
    }

    // The pieces bucket b renders, in the order an eager split of every primitive would give,
    // nearest first. Splits what no bucket has needed yet.
    std::vector<PieceRef> gather(int b, ReyesCounters &count) {
        const int bi = b % bucketsX_, bj = b / bucketsX_;
        std::vector<PieceRef> refs;
        for (int prim : bucketPrims_[size_t(b)]) {
            PrimitiveSlot &slot = entry(prim).slot;
            split(slot, count, [&](std::vector<Dicer::Bounded> &coarse) {
                // Coarse pieces of about two buckets square: their pieces live for a few buckets.
                const Vec2 most(2.0f * frame_.options.bucketX, 2.0f * frame_.options.bucketY);
                auto small = [&](const Piece &p) {
                    Vec2 size = p.rasterBound.hi - p.rasterBound.lo;
                    return size.x <= most.x && size.y <= most.y;
                };
                dicer_.split(entry(prim).root, small, coarse);
            });
            slot.forEachIn(bi, bj, [&](int c) {
                split(slot.slots[c], count, [&](std::vector<Piece> &pieces) {
                    dicer_.split(slot.children[size_t(c)], pieces);
                    if ((piecesSplit_ += pieces.size()) > budget_)
                        throw RibError(entry(prim).root.piece.primitive->primitive->where,
                                       "the frame dices into more than " + std::to_string(budget_) +
                                           " grids, over what the memory limit allows (Option "
                                           "\"limits\" \"memory\")");
                });
                slot.slots[c].forEachIn(bi, bj, [&](int k) { refs.push_back({prim, c, k}); });
            });
        }
        // Nearest first, so that occlusion culling finds the occluders before what they hide
        // (ties in split order: the same on any thread count).
        if (frame_.hiding.depthFilter == DepthFilter::Min)
            std::stable_sort(refs.begin(), refs.end(),
                             [&](PieceRef a, PieceRef c) { return piece(a).minZ < piece(c).minZ; });
        return refs;
    }
    static Bounds2f rasterBound(const Piece &piece) { return piece.rasterBound; }
    static Bounds2f rasterBound(const Dicer::Bounded &coarse) {
        return grown(coarse.rasterBound());
    }
    // The slot split once, by `make`; each child binned within the slot's buckets.
    template <typename Child, typename ChildSlot, typename Make>
    void split(SplitSlot<Child, ChildSlot> &slot, ReyesCounters &count, Make make) {
        std::lock_guard lock(slot.mutex);
        if (slot.split) return;
        auto t0 = Clock::now();
        slot.children.clear();  // (what a split that threw left)
        make(slot.children);
        slot.children.shrink_to_fit();
        // Binned as each child's bound says, within the slot's buckets: a child that reaches
        // past them (an estimated bound fell short) is counted.
        const size_t n = slot.children.size();
        std::vector<BucketSpan> spans(n);
        slot.slots.reset(new ChildSlot[n]);
        slot.start.assign(size_t(slot.span.count()) + 1, 0);
        for (size_t k = 0; k < n; ++k) {
            BucketSpan whole = span(rasterBound(slot.children[k]));
            spans[k] = whole.within(slot.span);
            if (spans[k].count() < whole.count()) ++count.clipped;
            slot.slots[k].buckets = spans[k].count();
            if constexpr (requires { slot.slots[k].span; }) slot.slots[k].span = spans[k];
            forEachBucket(spans[k], [&](int i, int j) { ++slot.start[slot.span.index(i, j) + 1]; });
        }
        for (size_t k = 1; k < slot.start.size(); ++k) slot.start[k] += slot.start[k - 1];
        slot.binned.resize(size_t(slot.start.back()));
        std::vector<int> fill(slot.start.begin(), slot.start.end() - 1);
        for (size_t k = 0; k < n; ++k)
            forEachBucket(spans[k], [&](int i, int j) {
                slot.binned[fill[slot.span.index(i, j)]++] = int(k);
            });
        slot.bytes = slot.heldBytes();
        pieceMemory_.add(slot.bytes);
        slot.split = true;
        count.dice.add(t0, Clock::now());
    }
    // A bucket is done with the slot: what it split into goes after its last bucket.
    template <typename Child, typename ChildSlot>
    void release(SplitSlot<Child, ChildSlot> &slot) {
        if (uint64_t freed = slot.release()) pieceMemory_.remove(freed);
    }
    // A root's raster bound, grown by a sixteenth of its size and a pixel: it is sampled at a
    // coarser spacing than its pieces' bounds, which can reach a little past it.
    static Bounds2f grown(Bounds2f r) {
        Vec2 pad = (r.hi - r.lo) * (1.0f / 16) + Vec2(1.0f);
        return {r.lo - pad, r.hi + pad};
    }
    template <typename F>
    static void forEachBucket(const BucketSpan &b, F f) {
        for (int j = b.y0; j <= b.y1; ++j)
            for (int i = b.x0; i <= b.x1; ++i) f(i, j);
    }
    // The buckets whose samples a raster bound can touch (grown by the filter's margin).
    BucketSpan span(Bounds2f r) const {
        const Options &o = frame_.options;
        PixelRect crop = frame_.camera.crop;
        int bw = o.bucketX, bh = o.bucketY;
        const PixelRect grow = frame_.film.sampleRect({0, 0, 0, 0});  // the filter margin only
        // Clamped first: a piece that passes behind the eye has an unbounded raster bound.
        r.lo = glm::clamp(r.lo, Vec2(-1e8f), Vec2(1e8f));
        r.hi = glm::clamp(r.hi, Vec2(-1e8f), Vec2(1e8f));
        int x0 = int(std::floor(r.lo.x)) + grow.x0 - crop.x0,
            x1 = int(std::floor(r.hi.x)) + grow.x1 - crop.x0;
        int y0 = int(std::floor(r.lo.y)) + grow.y0 - crop.y0,
            y1 = int(std::floor(r.hi.y)) + grow.y1 - crop.y0;
        if (x1 < 0 || y1 < 0) return {};
        return {std::max(0, x0 / bw - (x0 < 0)), std::min(bucketsX_ - 1, x1 / bw),
                std::max(0, y0 / bh - (y0 < 0)), std::min(bucketsY_ - 1, y1 / bh)};
    }

    const FrameContext &frame_;
    Dicer dicer_;
    size_t budget_;
    int bucketsX_ = 0, bucketsY_ = 0;
    // Per primitive, in chunks of ChunkEntries.
    static constexpr size_t ChunkEntries = 256;
    std::vector<std::unique_ptr<PrimitiveEntry[]>> chunks_;
    std::vector<std::vector<int>> bucketPrims_;  // per bucket, the primitives it reaches
    std::atomic<size_t> piecesSplit_{0};
    PerThread<ReyesCounters> counters_;
    // Each thread's shading points, whose arrays one grid after another reuses.
    tbb::enumerable_thread_specific<ShadingPoints> shadingPoints_;
    MemoryGauge gridMemory_, hiderMemory_, pieceMemory_;
};

}  // namespace

std::unique_ptr<VisibilityMethod> makeReyes(const FrameContext &frame) {
    return std::make_unique<Reyes>(frame);
}

}  // namespace penumbra
