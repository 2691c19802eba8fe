// Which frames to render (--frames): FrameBegin numbers as "12", "10-20", "1-100x5" (every
// fifth), or a comma list of those.
#pragma once

#include <string>
#include <vector>

namespace penumbra {

class FrameList {
  public:
    // Throws std::invalid_argument naming what is wrong with `text`.
    static FrameList parse(const std::string &text);
    bool contains(int frame) const;
    // How many frames the list names (a frame named twice counts once): the length of the
    // sequence when every frame is found. -1 past MaxCounted (1-1000000000 is a valid "all").
    long long count() const;
    static constexpr long long MaxCounted = 1000000;
    // The list's frames for which `found` is false, in order, up to `limit` of them.
    template <typename Found>
    std::vector<int> missing(Found found, size_t limit) const {
        std::vector<int> out;
        forEach([&](int f) {
            if (!found(f)) out.push_back(f);
            return out.size() < limit;
        });
        return out;
    }

  private:
    // Calls visit(frame) for every frame in order, once each, while it returns true.
    template <typename Visit>
    void forEach(Visit visit) const {
        for (size_t i = 0; i < ranges_.size(); ++i)
            for (long long f = ranges_[i].first; f <= ranges_[i].last; f += ranges_[i].step) {
                bool earlier = false;  // named by an earlier item of the list
                for (size_t j = 0; j < i && !earlier; ++j) earlier = inRange(ranges_[j], f);
                if (!earlier && !visit(int(f))) return;
            }
    }
    struct Range;
    static bool inRange(const Range &r, long long f) {
        return f >= r.first && f <= r.last && (f - r.first) % r.step == 0;
    }
    struct Range {
        long long first, last, step;
    };
    std::vector<Range> ranges_;
};

}  // namespace penumbra
