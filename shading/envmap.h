// Environment maps made by the pipeline: six cube faces (rendered with RenderMan's face
// cameras) resampled to the lat-long layout OIIO's environment() reads.
#pragma once

#include <string>
#include <vector>

#include "renderer/util/diagnostics.h"
#include "renderer/util/math.h"

namespace penumbra {

// The camera-from-world rotation of cube face k (px nx py ny pz nz), as RenderMan renders it.
Mat4 cubeFaceCameraFromWorld(int face);

// Resamples faces[6] (px nx py ny pz nz, each seen with field of view `fov` degrees) into a
// lat-long image and makes it a mipmapped environment texture. False (with a warning) on failure.
bool makeCubeFaceEnvironment(const std::string faces[6], const std::string &out, float fov,
                             Diagnostics &diagnostics, const SourceLocation &where);

// The same from faces in memory: six size x size RGB images, rows top first.
bool makeCubeFaceEnvironment(const std::vector<std::vector<float>> &faces, int size,
                             const std::string &out, float fov, Diagnostics &diagnostics,
                             const SourceLocation &where);

// World direction of lat-long texture coordinates (s, t), OIIO's y-up convention.
Vec3 latlongDirection(float s, float t);

}  // namespace penumbra
