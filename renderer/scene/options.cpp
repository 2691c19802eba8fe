#include "renderer/scene/options.h"

namespace penumbra {

void Options::effectiveScreenWindow(float w[4]) const {
    if (screenWindowSet) {
        for (int i = 0; i < 4; ++i) w[i] = screenWindow[i];
        return;
    }
    float a = aspect();
    if (a >= 1) {
        w[0] = -a, w[1] = a, w[2] = -1, w[3] = 1;
    } else {
        w[0] = -1, w[1] = 1, w[2] = -1 / a, w[3] = 1 / a;
    }
}

}  // namespace penumbra
