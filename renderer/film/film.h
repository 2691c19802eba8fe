// The film: filtered pixels for every channel of the frame, filled bucket by bucket.
#pragma once

#include <string>
#include <vector>

#include "renderer/film/filter.h"
#include "renderer/hider/hider.h"

namespace penumbra {

// The frame's channels: r g b a z, then one run per output variable.
struct ChannelLayout {
    struct Aov {
        std::string name;
        int components = 1;
        int offset = 0;  // into the hider's per-sample channels
    };
    std::vector<Aov> aovs;
    int aovFloats = 0;
    const Aov *find(const std::string &name) const {
        for (const Aov &a : aovs)
            if (a.name == name) return &a;
        return nullptr;
    }
};

class Film {
  public:
    Film(int xres, int yres, const PixelFilterSpec &filter, const ChannelLayout &layout);
    // Filters the resolved samples of one bucket into the pixels of `pixels`.
    void addBucket(const Hider &hider, const PixelRect &pixels);
    // Samples a bucket needs: its pixels grown by the filter radius.
    PixelRect sampleRect(const PixelRect &pixels) const;
    int width() const { return xres_; }
    int height() const { return yres_; }
    int floatsPerPixel() const { return 5 + layout_.aovFloats; }
    // Pixel data: r g b a z aov...
    const float *pixel(int x, int y) const {
        return &data_[(size_t(y) * xres_ + x) * floatsPerPixel()];
    }
    const ChannelLayout &layout() const { return layout_; }

  private:
    int xres_, yres_;
    FilterTable filter_;
    ChannelLayout layout_;
    std::vector<float> data_;
};

}  // namespace penumbra
