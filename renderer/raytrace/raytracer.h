// The ray tracer: camera rays for the ray-traced mode (a visibility method whose samples are
// the REYES hider's, same seed, same positions, times and lens points), and the shadow and
// traced rays shaders and lights ask for in either hider. Hits are shaded in batches, grouped
// by primitive, by the same shaders as grid vertices, each at its own sample's time.
#pragma once

#include <memory>

#include "renderer/raytrace/rayscene.h"
#include "renderer/render/frame.h"
#include "renderer/render/visibility.h"
#include "renderer/util/perthread.h"
#include "shading/rays.h"

namespace penumbra {

class RayTracer : public RayQueries {
  public:
    RayTracer(const RayScene &scene, const FrameContext &frame);
    void occluded(int n, const ShadowRay *rays, uint8_t *blocked) const override;
    void trace(int n, const TraceRay *rays, RayKind kind, int depth, Color *radiance,
               uint8_t *hit) const override;
    // The visibility method of the ray-traced mode.
    std::unique_ptr<VisibilityMethod> cameraRays();
    void addStats(FrameStats &stats) const;
    const RayScene &scene() const { return scene_; }

    // A ray followed through the transparent surfaces it meets.
    struct Path {
        Vec3 origin, dir;
        float tmin = 0, tmax = Infinity, time = 0;
        float width = 0, spread = 0;  // footprint cone
        uint32_t sampleIndex = 0, sampleSeed = 0;
        float depthPerT = 1;  // camera depth per unit of t (camera rays)
    };
    // What a path saw: composited colour, alpha, output values, the depth of its first surface.
    struct PathResults {
        std::vector<Color> color;
        std::vector<float> alpha, depth, values;
        std::vector<uint8_t> hit;
        std::vector<float> opaqueT;  // where the path met its first opaque surface (or infinity)
    };
    // Follows paths found at `depth` (0: camera rays, which also fill the output variables).
    void follow(int n, const Path *paths, int depth, PathResults &out) const;

  private:
    const RayScene &scene_;
    const FrameContext &frame_;
    ShadingSetup primary_, secondary_;  // camera hits write output variables; the rest do not
    ChannelLayout noOutputs_;
    int maxDepth_;
    // Rays by kind, points shaded and time tracing, per thread (counting is not a change).
    struct Counts {
        uint64_t rays[int(RayKind::Count)] = {}, shaded = 0;
        StageNanos time;
        Counts &operator+=(const Counts &o) {
            for (int k = 0; k < int(RayKind::Count); ++k) rays[k] += o.rays[k];
            shaded += o.shaded, time += o.time;
            return *this;
        }
    };
    PerThread<Counts> counts_;
};

}  // namespace penumbra
