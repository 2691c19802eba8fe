// Per-frame options: camera, image, sampling and limits. A plain value passed by const reference.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "renderer/hider/depthfilter.h"
#include "renderer/sampling/samples.h"
#include "renderer/scene/accuracy.h"
#include "renderer/scene/declarations.h"
#include "renderer/scene/transform.h"
#include "renderer/util/diagnostics.h"
#include "shading/specular.h"

namespace penumbra {

enum class ProjectionKind { Perspective, Orthographic };
// Which visibility method renders the frame: REYES's stochastic hider, or the ray tracer.
enum class HiderKind { Hidden, RayTrace };

// Quantize: round(zero + (one - zero) v + dither r), clamped to [min, max]. RI's Quantize
// request has zero 0; a Display's "quantize" parameter is [zero one min max] (PRMan's order).
struct Quantize {
    float one = 255, min = 0, max = 255, dither = 0.5f;
    float zero = 0;
    bool isFloat() const { return one == 0 && zero == 0; }
};

struct DisplaySpec {
    std::string name, type, mode;
    // OpenEXR: "string type" ["half"] stores halves; "string compression" (zip, piz, dwaa, ...).
    bool half = false;
    std::string compression;
    bool quantizeSet = false;
    Quantize quantize;
    SourceLocation where;
};

struct PixelFilterSpec {
    std::string name = "gaussian";
    float xwidth = 2, ywidth = 2;
};

struct Options {
    // Image
    int xres = 640, yres = 480;
    float pixelAspect = 1;
    float frameAspect = 0;  // 0: from the format
    bool screenWindowSet = false;
    float screenWindow[4] = {-1, 1, -1, 1};  // left right bottom top
    float cropWindow[4] = {0, 1, 0, 1};      // xmin xmax ymin ymax
    // Camera
    ProjectionKind projection = ProjectionKind::Orthographic;
    float fov = 90;
    float nearClip = 1e-10f, farClip = 1e30f;
    float shutterOpen = 0, shutterClose = 0;
    float fstop = 1e30f, focalLength = 0, focalDistance = 0;  // DepthOfField
    TransformKeys cameraFromWorld;
    // Sampling and film
    int pixelSamplesX = 2, pixelSamplesY = 2;
    // PixelVariance (0: off) and Hider "maxsamples" (0: 16 times PixelSamples): adaptive
    // sampling adds batches of PixelSamples to a pixel while its estimated variance is above.
    float pixelVariance = 0;
    int maxSamples = 0;
    PixelFilterSpec filter;
    float gain = 1, gamma = 1;
    Quantize colorQuantize;
    Quantize depthQuantize{0, 0, 0, 0};
    std::map<std::string, Quantize> aovQuantize;
    std::vector<DisplaySpec> displays;
    bool jitter = true;
    bool tiledTime = false;  // set by the renderer for time-sampled depth maps (SampleSettings)
    DepthFilter depthFilter = DepthFilter::Min;
    SamplerKind sampler = SamplerKind::Stratified;
    HiderKind hider = HiderKind::Hidden;
    // Option "trace": the deepest a chain of reflected or refracted rays goes, and the distance
    // a ray leaving a surface skips (on top of a small relative offset) so it does not meet it.
    int traceMaxDepth = 10;
    float traceBias = 0;
    // Option "shading" "string specular": "prman" (roughness/8, the default) or "ri3.2".
    SpecularConvention specular = SpecularConvention::PRMan;
    // Option "user", keyed "user:NAME" (for IfBegin conditions).
    std::map<std::string, Param> user;
    // Option "shutter" "offset": added to Shutter's times (and so to the motion keys they
    // select) when the world begins.
    float shutterOffset = 0;
    // Option "accuracy": overrides of the sampling and dicing settings (renderer/scene/accuracy).
    AccuracyOverrides accuracy;
    // Limits
    int bucketX = 32, bucketY = 32;
    int gridSize = 256;
    int eyeSplits = 48;
    // Option "limits" "memory" (MB): what one frame may hold; larger is a FILE:LINE error.
    double memoryLimitMB = 8192;
    // Option "limits" "texturememory" (KB, as PRMan's): the most texture tiles OIIO's cache
    // keeps in memory; past it, the least recently used tiles are dropped and read again.
    double textureMemoryKB = 256 * 1024;
    // Option "limits" "shaderloop": the iterations a shader's loop may run per point before the
    // frame ends with an error at the shader's line.
    int shaderLoopLimit = 10000000;
    // Option "limits" "programtimeout" (s): how long a RunProgram may take to answer.
    double programTimeout = 30;
    std::map<std::string, std::vector<std::string>> searchPaths;
    // Where the settings that size a frame's memory were given, for errors about them.
    struct Locations {
        SourceLocation format, pixelSamples, limits, worldBegin;
    } where;

    float aspect() const { return frameAspect > 0 ? frameAspect : xres * pixelAspect / yres; }
    // ScreenWindow as given, or RI's default from the frame aspect ratio.
    void effectiveScreenWindow(float w[4]) const;
    bool depthOfField() const {
        return projection == ProjectionKind::Perspective && fstop < 1e29f && focalLength > 0 &&
               focalDistance > 0;
    }
    bool motionBlur() const { return shutterClose > shutterOpen; }
};

}  // namespace penumbra
