// Environment maps made by the pipeline: six cube faces (rendered with RenderMan's face
// cameras) resampled to the lat-long layout OIIO's environment() reads.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "renderer/util/diagnostics.h"
#include "renderer/util/math.h"

namespace penumbra {

// An environment map the renderer made (Attribute "reflection"). A parallax map was rendered
// from `from` (world space) and carries the distance to what it sees as a fourth channel, so
// a lookup from a point can aim at what that point would see.
struct DistanceMap {
    int width = 0, height = 0;  // lat-long, as the texture
    std::vector<float> distance;
    // The nearest texel's distance in world direction d (any length).
    float at(const Vec3 &d) const;
};

struct MadeEnvironment {
    std::string file;
    Vec3 from{0.0f};
    std::shared_ptr<const DistanceMap> distance;  // a parallax map's distances, or none
};

// The camera-from-world rotation of cube face k (px nx py ny pz nz), as RenderMan renders it.
Mat4 cubeFaceCameraFromWorld(int face);

// Resamples faces[6] (px nx py ny pz nz, each seen with field of view `fov` degrees) into a
// lat-long image and makes it a mipmapped environment texture. False (with a warning) on failure.
bool makeCubeFaceEnvironment(const std::string faces[6], const std::string &out, float fov,
                             Diagnostics &diagnostics, const SourceLocation &where);

// The same from faces in memory: six size x size images of `channels` floats, rows top first.
// With a fourth channel (distance), the texture keeps RGB and `distance` gets the fourth.
bool makeCubeFaceEnvironment(const std::vector<std::vector<float>> &faces, int size, int channels,
                             const std::string &out, float fov, Diagnostics &diagnostics,
                             const SourceLocation &where, DistanceMap *distance = nullptr);

// World direction of lat-long texture coordinates (s, t), OIIO's y-up convention.
Vec3 latlongDirection(float s, float t);

}  // namespace penumbra
