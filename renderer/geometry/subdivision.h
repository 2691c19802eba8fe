// SubdivisionMesh: Catmull-Clark (and Loop) limit surfaces through OpenSubdiv's Bfr, one shape
// per quad face and one per quad sub-face of any other face.
#pragma once

#include <string>
#include <vector>

#include "renderer/geometry/builders.h"

namespace penumbra {

struct SubdivisionInput {
    std::string scheme;  // "catmull-clark" or "loop"
    std::vector<int> nverts, verts;
    std::vector<std::string> tags;
    std::vector<int> nargs, intargs;
    std::vector<float> floatargs;
};

// Checks the topology and tags (FILE:LINE errors) and builds the limit-surface shapes.
ShapeList buildSubdivisionMesh(const SubdivisionInput &input, const ParamList &params,
                               const SourceLocation &where, Diagnostics &diagnostics);

}  // namespace penumbra
