// Concave polygons with holes to triangles: bridge the holes into the outer loop, clip ears.
#pragma once

#include <array>
#include <vector>

#include "renderer/util/math.h"

namespace penumbra {

// loops[0] is the outer boundary, the rest are holes; each is a list of indices into points.
// Returns triangles as indices into points, wound like the outer loop. Degenerate input
// yields fewer (or no) triangles, never a crash.
std::vector<std::array<int, 3>> triangulatePolygon(const std::vector<Vec3> &points,
                                                   const std::vector<std::vector<int>> &loops);

// Newell's normal of a loop (unnormalised; zero for a degenerate loop).
Vec3 loopNormal(const std::vector<Vec3> &points, const std::vector<int> &loop);

}  // namespace penumbra
