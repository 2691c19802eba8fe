// Shapes kept from one frame to the next: a sequence that says the same geometry request again
// (a static set, an archive read every frame) gets the shapes already built, not new ones.
#pragma once

#include <cstdint>
#include <string>
#include <unordered_map>

#include "renderer/geometry/builders.h"

namespace penumbra {

class ShapeCache {
  public:
    // Requests whose shapes depend on their own words and the declarations only, not on the
    // attributes (a patch's basis) or the camera (curves facing it).
    static bool cacheable(const std::string &request);

    // The shapes built for `key` in this frame or the last, or nullptr.
    const ShapeList *find(uint64_t key) {
        if (auto it = current_.find(key); it != current_.end()) return &it->second;
        auto it = previous_.find(key);
        if (it == previous_.end()) return nullptr;
        ++reused_;
        return &(current_[key] = std::move(it->second));
    }
    void insert(uint64_t key, const ShapeList &shapes) { current_[key] = shapes; }
    // At every WorldEnd: what this frame did not use again is freed.
    void nextFrame() {
        previous_ = std::move(current_);
        current_.clear();
    }
    uint64_t reused() const { return reused_; }

  private:
    std::unordered_map<uint64_t, ShapeList> current_, previous_;
    uint64_t reused_ = 0;
};

}  // namespace penumbra
