// The interpreter: structured control flow over a running-state mask. A uniform condition
// picks a branch for the whole batch; a varying one splits the mask, and lanes that break,
// continue or return leave the masks of the levels they cross.
#include <algorithm>

#include "shading/rsl/exec.h"
#include "shading/rsl/lighting.h"

namespace penumbra::rsl {

namespace {

// Lanes that left through a break, continue or return of any level below `depth`.
void dropKilled(Exec &x, Mask &m, int depth) {
    if (m.count == 0) return;
    bool any = false;
    for (int l = 0; l < depth && !any; ++l)
        any = x.broken[size_t(l)].count > 0 || x.continued[size_t(l)].count > 0;
    if (!any) return;
    for (int l = 0; l < depth; ++l) {
        const Mask &b = x.broken[size_t(l)], &c = x.continued[size_t(l)];
        if (b.count == 0 && c.count == 0) continue;
        for (int i = 0; i < x.n; ++i)
            m.on[size_t(i)] &= uint8_t(!(b.on[size_t(i)] | c.on[size_t(i)]));
    }
    m.recount();
}

void addLanes(Mask &to, const Mask &from, int n) {
    if (to.on.size() != size_t(n)) to.clear(n);
    for (int i = 0; i < n; ++i) to.on[size_t(i)] |= from.on[size_t(i)];
    to.recount();
}

// The lanes of `m` where register `cond` is (or is not) true.
Mask split(Exec &x, const Mask &m, int cond, bool want) {
    Mask out;
    out.on.resize(size_t(x.n));
    const float *c = x.ptr(cond);
    for (int i = 0; i < x.n; ++i)
        out.on[size_t(i)] = uint8_t(m.on[size_t(i)] && ((c[i] != 0) == want));
    out.recount();
    return out;
}

void runBlock(Exec &x, const std::vector<Node> &nodes);

void runIf(Exec &x, const Node &node) {
    if (!x.varying(node.cond)) {
        runBlock(x, x.ptr(node.cond)[0] != 0 ? node.a : node.b);
        return;
    }
    Mask entry = x.mask;
    Mask thenMask = split(x, entry, node.cond, true);
    Mask elseMask = split(x, entry, node.cond, false);
    if (thenMask.count > 0) {
        x.mask = std::move(thenMask);
        runBlock(x, node.a);
    }
    if (elseMask.count > 0 && !node.b.empty()) {
        x.mask = std::move(elseMask);
        runBlock(x, node.b);
    }
    x.mask = std::move(entry);
    dropKilled(x, x.mask, node.depth);
}

void resetLevel(Exec &x, int level) {
    x.broken[size_t(level)].clear(x.n);
    x.continued[size_t(level)].clear(x.n);
}

void runLoop(Exec &x, const Node &node) {
    const int level = node.depth;
    Mask entry = x.mask;
    resetLevel(x, level);
    long long iterations = 0;
    for (;;) {
        if (++iterations > x.loopLimit)
            // (A run-time error at the shader's line ends the frame, as a RIB error does.)
            throw RibError(SourceLocation{node.pos.file, node.pos.line},
                           "a loop ran past " + std::to_string(x.loopLimit) + " iterations");
        runBlock(x, node.a);  // the condition
        if (!x.varying(node.cond)) {
            if (x.ptr(node.cond)[0] == 0) break;
        } else {
            x.mask = split(x, x.mask, node.cond, true);
            if (x.mask.count == 0) break;
        }
        Mask iteration = x.mask;
        runBlock(x, node.b);
        // Lanes that continued rejoin for the step; lanes that broke (here or further out) stay
        // out.
        x.mask = std::move(iteration);
        x.continued[size_t(level)].clear(x.n);
        dropKilled(x, x.mask, level + 1);
        if (x.mask.count == 0) break;
        runBlock(x, node.c);
    }
    x.mask = std::move(entry);
    resetLevel(x, level);
    dropKilled(x, x.mask, level);
}

void runScope(Exec &x, const Node &node) {
    Mask entry = x.mask;
    resetLevel(x, node.depth);
    runBlock(x, node.a);
    x.mask = std::move(entry);
    resetLevel(x, node.depth);
    dropKilled(x, x.mask, node.depth);
}

void leave(Exec &x, std::vector<Mask> &level, int target) {
    Mask &m = level[size_t(target)];
    if (m.on.size() != size_t(x.n)) m.clear(x.n);
    addLanes(m, x.mask, x.n);
    x.mask.clear(x.n);
}

void runBlock(Exec &x, const std::vector<Node> &nodes) {
    for (const Node &node : nodes) {
        if (x.mask.count == 0) return;
        switch (node.kind) {
            case NodeKind::Op:
                node.op.kernel(x, node.op);
                break;
            case NodeKind::If:
                runIf(x, node);
                break;
            case NodeKind::Loop:
                runLoop(x, node);
                break;
            case NodeKind::Scope:
                runScope(x, node);
                break;
            case NodeKind::Break:
                leave(x, x.broken, node.target);
                break;
            case NodeKind::Continue:
                leave(x, x.continued, node.target);
                break;
            case NodeKind::Illuminance:
            case NodeKind::Illuminate:
            case NodeKind::Solar: {
                Mask entry = x.mask;
                runLighting(x, node, [&](const std::vector<Node> &body) { runBlock(x, body); });
                x.mask = std::move(entry);
                dropKilled(x, x.mask, node.depth);
                break;
            }
        }
    }
}

}  // namespace

void execute(Exec &x, const std::vector<Node> &nodes) { runBlock(x, nodes); }

void prepare(Exec &x, const Program &program, int n) {
    x.program = &program;
    x.n = n;
    const size_t count = program.regs.size();
    x.offset.resize(count);
    size_t total = 0;
    for (size_t r = 0; r < count; ++r) {
        const Register &reg = program.regs[r];
        x.offset[r] = total;
        total += size_t(reg.slots) * (reg.varying ? size_t(n) : 1);
    }
    // Temporaries are written before they are read, under the same mask: only variables (and
    // what derivatives read across points) start from zero, not the whole register file.
    if (x.arena.size() < total) x.arena.resize(total);
    x.strings.resize(count);
    for (size_t r = 0; r < count; ++r) {
        const Register &reg = program.regs[r];
        if (reg.type.base == Base::String) {
            x.strings[r] = reg.strings;
            x.strings[r].resize(size_t(std::max(1, reg.type.arraySize)));
            continue;
        }
        float *p = x.arena.data() + x.offset[r];
        if (reg.init.empty()) {
            if ((!reg.name.empty() && !reg.writtenOnEntry) || reg.clearFirst)
                std::fill(p, p + size_t(reg.slots) * (reg.varying ? size_t(n) : 1), 0.0f);
            continue;
        }
        const size_t stride = reg.varying ? size_t(n) : 1;
        for (int s = 0; s < reg.slots; ++s) {
            float v = size_t(s) < reg.init.size() ? reg.init[size_t(s)] : 0.0f;
            std::fill(p + size_t(s) * stride, p + size_t(s + 1) * stride, v);
        }
    }
    x.mask.setAll(n);
    x.broken.assign(size_t(program.loopLevels + 1), Mask{});
    x.continued.assign(size_t(program.loopLevels + 1), Mask{});
    for (size_t l = 0; l < x.broken.size(); ++l) resetLevel(x, int(l));
}

}  // namespace penumbra::rsl
