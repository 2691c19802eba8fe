#include "renderer/scene/transform.h"

namespace penumbra {

bool TransformKeys::isMoving() const {
    for (size_t i = 1; i < matrices.size(); ++i)
        if (matrices[i] != matrices[0]) return true;
    return false;
}

Mat4 matrixAt(const std::vector<float> &times, const std::vector<Mat4> &matrices, float time) {
    if (matrices.size() == 1) return matrices[0];
    int k;
    float f;
    findKey(times, time, &k, &f);
    if (f == 0) return matrices[k];
    if (f == 1) return matrices[k + 1];
    return matrices[k] * double(1 - f) + matrices[k + 1] * double(f);
}

Mat4 TransformKeys::at(float time) const { return matrixAt(times, matrices, time); }

std::vector<float> mergeTimes(const std::vector<float> &a, const std::vector<float> &b) {
    std::vector<float> out;
    size_t i = 0, j = 0;
    while (i < a.size() || j < b.size()) {
        float v;
        if (j >= b.size() || (i < a.size() && a[i] < b[j]))
            v = a[i++];
        else if (i >= a.size() || b[j] < a[i])
            v = b[j++];
        else {
            v = a[i++];
            ++j;
        }
        if (out.empty() || out.back() != v) out.push_back(v);
    }
    return out;
}

TransformKeys TransformKeys::fromKeys(std::vector<float> times, std::vector<Mat4> matrices) {
    TransformKeys k;
    k.times = std::move(times);
    k.matrices = std::move(matrices);
    return k;
}

TransformKeys TransformKeys::then(const TransformKeys &rhs) const {
    if (matrices.size() == 1 && rhs.matrices.size() == 1) {
        TransformKeys r = *this;
        r.matrices[0] = matrices[0] * rhs.matrices[0];
        return r;
    }
    // A static side takes the other side's times.
    std::vector<float> t = matrices.size() == 1       ? rhs.times
                           : rhs.matrices.size() == 1 ? times
                                                      : mergeTimes(times, rhs.times);
    TransformKeys r;
    r.times = t;
    r.matrices.clear();
    for (float time : t) r.matrices.push_back(at(time) * rhs.at(time));
    return r;
}

TransformKeys TransformKeys::then(const Mat4 &rhs) const {
    TransformKeys r = *this;
    for (Mat4 &m : r.matrices) m = m * rhs;
    return r;
}

std::vector<float> shutterKeys(const std::vector<float> &keys, float open, float close) {
    std::vector<float> t{open};
    if (keys.size() > 1 && close > open) {
        for (float k : keys)
            if (k > open && k < close) t.push_back(k);
        t.push_back(close);
    }
    return t;
}

}  // namespace penumbra
