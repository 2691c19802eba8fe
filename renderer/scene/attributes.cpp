#include "renderer/scene/attributes.h"

#include <algorithm>

namespace penumbra {

static Basis makeBasis(std::initializer_list<float> v, int step) {
    Basis b;
    std::copy(v.begin(), v.end(), b.m);
    b.step = step;
    return b;
}

Basis Basis::bezier() { return makeBasis({-1, 3, -3, 1, 3, -6, 3, 0, -3, 3, 0, 0, 1, 0, 0, 0}, 3); }
Basis Basis::bspline() {
    const float s = 1.0f / 6;
    return makeBasis(
        {-s, 3 * s, -3 * s, s, 3 * s, -6 * s, 3 * s, 0, -3 * s, 0, 3 * s, 0, s, 4 * s, s, 0}, 1);
}
Basis Basis::catmullRom() {
    return makeBasis({-0.5f, 1.5f, -1.5f, 0.5f, 1, -2.5f, 2, -0.5f, -0.5f, 0, 0.5f, 0, 0, 1, 0, 0},
                     1);
}
Basis Basis::hermite() {
    return makeBasis({2, 1, -2, 1, -3, -2, 3, -1, 0, 1, 0, 0, 1, 0, 0, 0}, 2);
}
Basis Basis::power() { return makeBasis({1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1}, 4); }

}  // namespace penumbra
