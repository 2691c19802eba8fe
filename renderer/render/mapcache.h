// The depth maps a sequence keeps from frame to frame (and the passes of one frame share).
#pragma once

#include <cstdint>
#include <memory>
#include <mutex>
#include <vector>

#include "shading/shadowmap.h"

namespace penumbra {

// Depth maps kept across the frames of a sequence, keyed by the view and by what the view sees,
// so a map is rendered again only when something it sees moved or changed. Only the maps the
// last frame used are kept, so a long sequence does not accumulate them.
class MapCache {
  public:
    // A map whose key matches and whose numbers (`print`) agree within a tolerance;
    // `earlierFrame` says whether an earlier frame made it (else a pass of this frame did).
    std::shared_ptr<const ShadowMap> find(uint64_t key, const std::vector<float> &print,
                                          bool *earlierFrame);
    void insert(uint64_t key, std::vector<float> print, std::shared_ptr<const ShadowMap> map);
    // Call between frames: maps the finished frame did not use are dropped.
    void nextFrame();

  private:
    struct Entry {
        uint64_t key;
        std::vector<float> print;
        std::shared_ptr<const ShadowMap> map;
    };
    std::mutex mutex_;
    std::vector<Entry> previous_, current_;
};

}  // namespace penumbra
