// The shading language's library functions: a table of overloads, each with its signature and
// the kernel that computes it over a batch.
#pragma once

#include <string>
#include <vector>

#include "shading/rsl/exec.h"

namespace penumbra::rsl {

enum BuiltinFlag : unsigned {
    Pure = 1,           // depends on its arguments alone: folded when they are constants
    AlwaysVarying = 2,  // varying even for uniform arguments (noise of P, lights, random)
    NeedsDerivs = 4,    // reads neighbouring points (Du, area, texture filter widths)
    NeedsLights = 8,    // ambient, diffuse, specular...
    ReadsTextures = 16,
    SideEffect = 32,  // printf: never removed
    SpaceName = 64,   // the first argument names a coordinate system
    ColorSpaceName = 128,
    OptionalPairs = 256  // trailing "name", value pairs (texture's "blur", 0.1)
};

// Signature codes: f float, c color, p point, v vector, n normal, m matrix, s string, x void;
// t a point, vector or normal; T any triple (colour too); g float or any triple (every g of a
// call takes the widest); A an array of floats or of one triple type (its element counts as a
// g); a any type (for printf); the return code g/t/T is the type those arguments unified to.
// A parameter list may end in '.' (more of any type); '&' before a code marks an output.
struct Builtin {
    const char *name;
    const char *ret;
    const char *params;
    Kernel kernel;
    unsigned flags;
};

const std::vector<Builtin> &builtinTable();

// Whether a space name is one the shading context knows at compile time (the named ones of the
// specification; user coordinate systems are checked when the shader runs).
bool isStandardSpace(const std::string &name);
bool isColorSpace(const std::string &name);

// Kernels the compiler emits for casts with a space name.
void castPoint(Exec &, const Instr &);  // text: the space; imm: 0 point, 1 vector, 2 normal
void castMatrix(Exec &, const Instr &);
void castColor(Exec &, const Instr &);  // text: the colour space

}  // namespace penumbra::rsl
