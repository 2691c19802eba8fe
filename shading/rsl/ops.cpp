#include "shading/rsl/ops.h"

#include <algorithm>
#include <cmath>

namespace penumbra::rsl::ops {

namespace {

// One component of every point, unmasked: contiguous loops the compiler vectorises, one per
// combination of varying and uniform operands (the common case of a whole batch).
template <typename F>
inline void binaryRow(float *d, const float *a, bool av, const float *b, bool bv, int n, F f) {
    if (av && bv)
        for (int i = 0; i < n; ++i) d[i] = f(a[i], b[i]);
    else if (av)
        for (int i = 0, bu = 0; i < n; ++i) d[i] = f(a[i], b[bu]);
    else if (bv)
        for (int i = 0, au = 0; i < n; ++i) d[i] = f(a[au], b[i]);
    else
        std::fill(d, d + n, f(a[0], b[0]));
}

// dst = f(a, b) over every slot of dst.
template <typename F>
inline void binary(Exec &x, const Instr &in, F f) {
    const int slots = x.slots(in.dst);
    const bool v = x.varying(in.dst);
    Arg d = x.arg(in.dst), a = x.arg(in.args[0]), b = x.arg(in.args[1]);
    if (slots == 1) d.cs = a.cs = b.cs = 0;
    if (v && x.mask.all) {
        for (int c = 0; c < slots; ++c)
            binaryRow(d.p + c * d.cs, a.p + c * a.cs, a.is != 0, b.p + c * b.cs, b.is != 0, x.n, f);
        return;
    }
    for (int c = 0; c < slots; ++c)
        forLanes(x, v, [&](int i) { d.at(c, i) = f(a(c, i), b(c, i)); });
}

template <typename F>
inline void unary(Exec &x, const Instr &in, F f) {
    const int slots = x.slots(in.dst);
    const bool v = x.varying(in.dst);
    Arg d = x.arg(in.dst), a = x.arg(in.args[0]);
    if (v && x.mask.all && a.is != 0) {
        for (int c = 0; c < slots; ++c) {
            float *dc = d.p + c * d.cs;
            const float *ac = a.p + c * a.cs;
            for (int i = 0; i < x.n; ++i) dc[i] = f(ac[i]);
        }
        return;
    }
    for (int c = 0; c < slots; ++c) forLanes(x, v, [&](int i) { d.at(c, i) = f(a(c, i)); });
}

// A comparison of every component: 1 where all agree with f.
template <typename F>
inline void compareAll(Exec &x, const Instr &in, F f, bool all) {
    const int comps = std::max(x.slots(in.args[0]), x.slots(in.args[1]));
    Arg d = x.arg(in.dst), a = x.arg(in.args[0]), b = x.arg(in.args[1]);
    forLanes(x, x.varying(in.dst), [&](int i) {
        bool same = true;
        for (int c = 0; c < comps; ++c) same = same && f(a(c, i), b(c, i));
        d.at(0, i) = float(all ? same : !same);
    });
}

}  // namespace

void copy(Exec &x, const Instr &in) {
    const int slots = x.slots(in.dst);
    const bool v = x.varying(in.dst);
    const int stride = x.stride(in.dst), src = in.args[0];
    const int srcSlots = x.slots(src), srcStride = x.stride(src);
    float *d = x.ptr(in.dst);
    const float *a = x.ptr(src);
    const int is = x.varying(src) ? 1 : 0;
    for (int c = 0; c < slots; ++c) {
        float *dc = d + size_t(c) * stride;
        const float *ac = a + size_t(srcSlots == 1 ? 0 : c) * srcStride;
        if (v && x.mask.all && is == 1) {
            std::copy(ac, ac + x.n, dc);
            continue;
        }
        forLanes(x, v, [&](int i) { dc[i] = ac[i * is]; });
    }
}

void copyString(Exec &x, const Instr &in) {
    x.strings[size_t(in.dst)] = x.strings[size_t(in.args[0])];
}

void add(Exec &x, const Instr &in) {
    binary(x, in, [](float a, float b) { return a + b; });
}
void sub(Exec &x, const Instr &in) {
    binary(x, in, [](float a, float b) { return a - b; });
}
void mul(Exec &x, const Instr &in) {
    binary(x, in, [](float a, float b) { return a * b; });
}
// Division by zero gives 0, as the shading language's implementations do, not Inf.
void div(Exec &x, const Instr &in) {
    binary(x, in, [](float a, float b) { return b != 0 ? a / b : 0.0f; });
}
void neg(Exec &x, const Instr &in) {
    unary(x, in, [](float a) { return -a; });
}
void logicalNot(Exec &x, const Instr &in) {
    unary(x, in, [](float a) { return float(a == 0); });
}
void logicalAnd(Exec &x, const Instr &in) {
    binary(x, in, [](float a, float b) { return float(a != 0 && b != 0); });
}
void logicalOr(Exec &x, const Instr &in) {
    binary(x, in, [](float a, float b) { return float(a != 0 || b != 0); });
}
void less(Exec &x, const Instr &in) {
    binary(x, in, [](float a, float b) { return float(a < b); });
}
void greater(Exec &x, const Instr &in) {
    binary(x, in, [](float a, float b) { return float(a > b); });
}
void lessEqual(Exec &x, const Instr &in) {
    binary(x, in, [](float a, float b) { return float(a <= b); });
}
void greaterEqual(Exec &x, const Instr &in) {
    binary(x, in, [](float a, float b) { return float(a >= b); });
}
void equal(Exec &x, const Instr &in) {
    compareAll(
        x, in, [](float a, float b) { return a == b; }, true);
}
void notEqual(Exec &x, const Instr &in) {
    compareAll(
        x, in, [](float a, float b) { return a == b; }, false);
}
void stringEqual(Exec &x, const Instr &in) {
    x.ptr(in.dst)[0] = float(x.str(in.args[0]) == x.str(in.args[1]));
}
void stringNotEqual(Exec &x, const Instr &in) {
    x.ptr(in.dst)[0] = float(x.str(in.args[0]) != x.str(in.args[1]));
}

void dot(Exec &x, const Instr &in) {
    Arg d = x.arg(in.dst), a = x.arg(in.args[0]), b = x.arg(in.args[1]);
    forLanes(x, x.varying(in.dst), [&](int i) {
        d.at(0, i) = a(0, i) * b(0, i) + a(1, i) * b(1, i) + a(2, i) * b(2, i);
    });
}

void cross(Exec &x, const Instr &in) {
    Arg d = x.arg(in.dst), a = x.arg(in.args[0]), b = x.arg(in.args[1]);
    forLanes(x, x.varying(in.dst),
             [&](int i) { setTriple(d, i, glm::cross(triple(a, i), triple(b, i))); });
}

void select(Exec &x, const Instr &in) {
    const int slots = x.slots(in.dst);
    Arg d = x.arg(in.dst), c = x.arg(in.args[0]), a = x.arg(in.args[1]), b = x.arg(in.args[2]);
    c.cs = 0;
    for (int k = 0; k < slots; ++k)
        forLanes(x, x.varying(in.dst),
                 [&](int i) { d.at(k, i) = c(0, i) != 0 ? a(k, i) : b(k, i); });
}

void selectString(Exec &x, const Instr &in) {
    x.strRef(in.dst) = x.ptr(in.args[0])[0] != 0 ? x.str(in.args[1]) : x.str(in.args[2]);
}

void matrixMultiply(Exec &x, const Instr &in) {
    Arg d = x.arg(in.dst), a = x.arg(in.args[0]), b = x.arg(in.args[1]);
    forLanes(x, x.varying(in.dst),
             [&](int i) { setMatrix(d, i, matrixAt(b, i) * matrixAt(a, i)); });
}

void matrixDivide(Exec &x, const Instr &in) {
    Arg d = x.arg(in.dst), a = x.arg(in.args[0]), b = x.arg(in.args[1]);
    forLanes(x, x.varying(in.dst),
             [&](int i) { setMatrix(d, i, glm::inverse(matrixAt(b, i)) * matrixAt(a, i)); });
}

// Array elements: indices are clamped into the array (an out-of-range index is the shader
// author's error; it must not read or write outside the register).
void indexGet(Exec &x, const Instr &in) {
    const int comps = x.comps(in.dst), length = in.imm;
    Arg d = x.arg(in.dst), ix = x.arg(in.args[1]);
    forLanes(x, x.varying(in.dst), [&](int i) {
        int e = std::clamp(toInt(ix(0, i)), 0, length - 1);
        Arg a = x.arg(in.args[0], e);
        for (int c = 0; c < comps; ++c) d.at(c, i) = a(c, i);
    });
}

void indexSet(Exec &x, const Instr &in) {
    const int comps = x.comps(in.dst), length = in.imm;
    Arg ix = x.arg(in.args[0]), v = x.arg(in.args[1]);
    if (x.slots(in.args[1]) == 1) v.cs = 0;
    forLanes(x, x.varying(in.dst), [&](int i) {
        int e = std::clamp(toInt(ix(0, i)), 0, length - 1);
        Arg d = x.arg(in.dst, e);
        for (int c = 0; c < comps; ++c) d.at(c, i) = v(c, i);
    });
}

void componentGet(Exec &x, const Instr &in) {
    const int comps = x.comps(in.args[0]);
    Arg d = x.arg(in.dst), a = x.arg(in.args[0]), ix = x.arg(in.args[1]);
    forLanes(x, x.varying(in.dst),
             [&](int i) { d.at(0, i) = a(std::clamp(toInt(ix(0, i)), 0, comps - 1), i); });
}

void componentSet(Exec &x, const Instr &in) {
    const int comps = x.comps(in.dst);
    Arg d = x.arg(in.dst), ix = x.arg(in.args[0]), v = x.arg(in.args[1]);
    forLanes(x, x.varying(in.dst),
             [&](int i) { d.at(std::clamp(toInt(ix(0, i)), 0, comps - 1), i) = v(0, i); });
}

void stringIndexGet(Exec &x, const Instr &in) {
    int e = std::clamp(toInt(x.ptr(in.args[1])[0]), 0, in.imm - 1);
    x.strRef(in.dst) = x.str(in.args[0], e);
}

void stringIndexSet(Exec &x, const Instr &in) {
    int e = std::clamp(toInt(x.ptr(in.args[0])[0]), 0, in.imm - 1);
    x.strRef(in.dst, e) = x.str(in.args[1]);
}

}  // namespace penumbra::rsl::ops
