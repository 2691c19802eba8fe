#include "renderer/render/mapcache.h"

#include <algorithm>
#include <cmath>

namespace penumbra {

namespace {

// Equal within a relative 1e-4 (absolute below 1): above the float roundings of positions seen
// through another camera (1e-5 measured), far below any motion that shows.
bool samePrint(const std::vector<float> &a, const std::vector<float> &b) {
    if (a.size() != b.size()) return false;
    for (size_t i = 0; i < a.size(); ++i)
        if (!(std::abs(a[i] - b[i]) <= 1e-4f * std::max({1.0f, std::abs(a[i]), std::abs(b[i])})))
            return false;
    return true;
}

}  // namespace

std::shared_ptr<const ShadowMap> MapCache::find(uint64_t key, const std::vector<float> &print,
                                                bool *earlierFrame) {
    std::lock_guard lock(mutex_);
    *earlierFrame = false;
    for (const Entry &e : current_)
        if (e.key == key && samePrint(e.print, print)) return e.map;
    for (const Entry &e : previous_)
        if (e.key == key && samePrint(e.print, print)) {
            current_.push_back(e);
            *earlierFrame = true;
            return e.map;
        }
    return nullptr;
}

void MapCache::insert(uint64_t key, std::vector<float> print,
                      std::shared_ptr<const ShadowMap> map) {
    std::lock_guard lock(mutex_);
    current_.push_back({key, std::move(print), std::move(map)});
}

void MapCache::nextFrame() {
    std::lock_guard lock(mutex_);
    previous_ = std::move(current_);
    current_.clear();
}

}  // namespace penumbra
