// The operators' kernels: what the compiler emits for assignments, arithmetic, comparisons,
// selection, indexing and casts.
#pragma once

#include "shading/rsl/exec.h"

namespace penumbra::rsl::ops {

void copy(Exec &, const Instr &);  // dst = a (a float fills every component)
void copyString(Exec &, const Instr &);
void add(Exec &, const Instr &);  // componentwise, a float operand repeats
void sub(Exec &, const Instr &);
void mul(Exec &, const Instr &);
void div(Exec &, const Instr &);
void neg(Exec &, const Instr &);
void logicalNot(Exec &, const Instr &);
void logicalAnd(Exec &, const Instr &);
void logicalOr(Exec &, const Instr &);
void dot(Exec &, const Instr &);
void cross(Exec &, const Instr &);
void less(Exec &, const Instr &);
void greater(Exec &, const Instr &);
void lessEqual(Exec &, const Instr &);
void greaterEqual(Exec &, const Instr &);
void equal(Exec &, const Instr &);  // all components equal
void notEqual(Exec &, const Instr &);
void stringEqual(Exec &, const Instr &);
void stringNotEqual(Exec &, const Instr &);
void select(Exec &, const Instr &);  // dst = a ? b : c
void selectString(Exec &, const Instr &);
void matrixMultiply(Exec &, const Instr &);  // a then b, as RSL's a * b
void matrixDivide(Exec &, const Instr &);    // a * inverse(b)
void indexGet(Exec &, const Instr &);        // dst = a[b] (array element; imm: array length)
void indexSet(Exec &, const Instr &);        // dst[a] = b
void componentGet(Exec &, const Instr &);    // dst = a[b] of a triple or matrix
void componentSet(Exec &, const Instr &);    // dst[a] = b
void stringIndexGet(Exec &, const Instr &);
void stringIndexSet(Exec &, const Instr &);  // dst[a] = b

}  // namespace penumbra::rsl::ops
