// A transform with motion keys {t_i, M_i}: one key is static; between keys, linear; outside, held.
#pragma once

#include <vector>

#include "renderer/util/keys.h"
#include "renderer/util/math.h"

namespace penumbra {

struct TransformKeys {
    std::vector<float> times{0.0f};
    std::vector<Mat4> matrices{Mat4(1.0)};

    bool isMoving() const;
    Mat4 at(float time) const;
    // this * rhs at the union of both key times (rhs applies to points first).
    TransformKeys then(const TransformKeys &rhs) const;
    TransformKeys then(const Mat4 &rhs) const;
    static TransformKeys fromKeys(std::vector<float> times, std::vector<Mat4> matrices);
};

// Union of two sorted key-time lists.
std::vector<float> mergeTimes(const std::vector<float> &a, const std::vector<float> &b);
// The key times a shutter sees of motion keyed at `keys`: its open and close and the keys strictly
// between (keys may lie anywhere, one pair for a whole shot); only `open` when the shutter is
// closed or there is one key.
std::vector<float> shutterKeys(const std::vector<float> &keys, float open, float close);
// Matrices keyed at `times`, at any time: linear between keys, held outside them.
Mat4 matrixAt(const std::vector<float> &times, const std::vector<Mat4> &matrices, float time);

}  // namespace penumbra
