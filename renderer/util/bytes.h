// The heap bytes a container holds, for the memory categories of --stats.
#pragma once

#include <cstddef>
#include <vector>

namespace penumbra {

template <typename T>
size_t heapBytes(const std::vector<T> &v) {
    return v.capacity() * sizeof(T);
}
template <typename T>
size_t heapBytes(const std::vector<std::vector<T>> &v) {
    size_t n = v.capacity() * sizeof(std::vector<T>);
    for (const std::vector<T> &inner : v) n += heapBytes(inner);
    return n;
}

}  // namespace penumbra
