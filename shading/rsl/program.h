// A compiled shader: registers (its variables, parameters, globals, constants and temporaries)
// and a tree of nodes (operations and structured control flow) that the interpreter runs over a
// whole batch of points at once.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "shading/rsl/ast.h"
#include "shading/rsl/type.h"

namespace penumbra::rsl {

struct Exec;
struct Instr;
// One operation over the active points: reads and writes registers through `Exec`.
using Kernel = void (*)(Exec &, const Instr &);

struct Register {
    Type type;  // storage resolved to Uniform or Varying
    bool varying = false;
    int slots = 1;  // floats per point (components x array length); 0: unused, takes no room
    bool constant = false;             // a compile-time constant: `init` is its value
    std::vector<float> init;           // the initial value (constants, parameter defaults)
    std::vector<std::string> strings;  // string registers: their values (arrays: one each)
    std::string name;                  // variables and parameters; empty for temporaries
    // Read where it may not have been written (a derivative's neighbours): zeroed before a run,
    // as named variables are, so an image never depends on what a thread's last batch left.
    bool clearFirst = false;
    bool writtenOnEntry = false;  // a parameter with a default: given or computed before the body
};

struct Instr {
    Kernel kernel = nullptr;
    int dst = -1;
    std::vector<int> args;
    int imm = 0;       // an operation's own integer (component, space, count)
    float fimm = 0;    // and float
    std::string text;  // and text (a space name, a function's name for messages)
    const struct Builtin *builtin = nullptr;
    SourcePos pos;
};

enum class NodeKind { Op, If, Loop, Scope, Break, Continue, Illuminance, Illuminate, Solar };

struct Node {
    NodeKind kind = NodeKind::Op;
    Instr op;                   // Op
    int cond = -1;              // If, Loop: the condition register
    int depth = 0;              // enclosing loop levels (Loop, Scope: its own level)
    int target = 0;             // Break, Continue: the level they leave
    std::vector<Node> a, b, c;  // If: then, else; Loop: condition code, body, step; others: body
    int args[4] = {-1, -1, -1, -1};  // illuminance: category, P, axis, angle (-1: absent)
    SourcePos pos;
};

// Globals a shader reads and writes, by name: bound to the batch before a run, read after.
// What a global starts each run with, decided when it is compiled (not by name per batch).
enum class GlobalInput : uint8_t {
    None,
    P,
    N,
    Ng,
    I,
    dPdu,
    dPdv,
    Cs,
    Os,
    u,
    v,
    s,
    t,
    du,
    dv,
    E,
    time,
    dtime,
    ncomps,
    alpha
};

struct GlobalBinding {
    std::string name;
    int reg = -1;
    bool written = false;
    GlobalInput input = GlobalInput::None;
};

struct Parameter {
    std::string name;
    Type type;
    int reg = -1;
    bool output = false;
    std::vector<Node> init;  // computes the default, for instances that give no value
};

struct Program {
    ShaderKind kind = ShaderKind::Surface;
    std::string name;
    SourcePos pos;
    std::vector<Register> regs;
    std::vector<Node> body;
    std::vector<Parameter> params;
    std::vector<GlobalBinding> globals;
    int loopLevels = 0;            // deepest nesting of loops and scopes
    bool usesDerivatives = false;  // Du, Dv, area, calculatenormal, texture filters
    bool usesLights = false;       // illuminance, ambient, diffuse, specular...
    bool hasIlluminate = false;    // light shaders: illuminate or solar (not an ambient light)
    bool readsTextures = false;
    bool usesSpaces = false;       // named coordinate systems (casts, transform)
    bool usesLightsource = false;  // lightsource(): lights send all their parameters
    std::string category;          // light shaders: the __category parameter's default
    int findGlobal(const std::string &n) const {
        for (const GlobalBinding &g : globals)
            if (g.name == n) return g.reg;
        return -1;
    }
    const Parameter *findParam(const std::string &n) const {
        for (const Parameter &p : params)
            if (p.name == n) return &p;
        return nullptr;
    }
};

}  // namespace penumbra::rsl
