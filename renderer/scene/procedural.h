// A Procedural request kept for the frame (DelayedReadArchive, RunProgram): its geometry is read
// only when a view of the frame can see its bound, in the RI state the request was met in.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "renderer/scene/attributes.h"
#include "renderer/scene/declarations.h"
#include "renderer/scene/options.h"
#include "renderer/scene/transform.h"

namespace penumbra {

struct Procedural;
struct ProceduralGeometry;
class Diagnostics;
// Reads a procedural's RIB: the RI layer (renderer/ri) supplies it, so the renderer reads
// procedurals without depending on the RI state machine.
using ProceduralReader = ProceduralGeometry (*)(const Procedural &, Diagnostics &);

struct Procedural {
    enum class Kind { DelayedReadArchive, RunProgram };
    Kind kind = Kind::DelayedReadArchive;
    std::string file;  // the archive, or the program and its arguments
    std::string data;  // RunProgram: the data block handed to the program
    Bounds3f bound;    // object space, as the request gave it
    // The state it was met in: what its RIB starts from.
    TransformKeys worldFromObject;
    std::shared_ptr<const Attributes> attributes;
    Declarations declarations;
    Options options;
    std::map<std::string, int> lightHandles;
    std::vector<std::string> archivePath;  // the including file's folder, then the search path
    int frame = 0;
    int depth = 0;  // procedurals read from procedurals
    SourceLocation where;
    ProceduralReader reader = nullptr;
};

struct Primitive;

// What reading a procedural gives: primitives, and procedurals of its own.
struct ProceduralGeometry {
    std::vector<Primitive> primitives;
    std::vector<Procedural> procedurals;
};

}  // namespace penumbra
