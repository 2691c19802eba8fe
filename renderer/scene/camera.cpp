#include "renderer/scene/camera.h"

#include <cmath>

namespace penumbra {

Camera Camera::fromOptions(const Options &o) {
    Camera c;
    c.projection = o.projection;
    c.screenScale =
        o.projection == ProjectionKind::Perspective ? 1.0f / std::tan(radians(o.fov) * 0.5f) : 1.0f;
    o.effectiveScreenWindow(c.screenWindow);
    c.xres = o.xres;
    c.yres = o.yres;
    c.nearClip = o.nearClip;
    c.farClip = o.farClip;
    c.depthOfField = o.depthOfField();
    if (c.depthOfField) {
        c.lensRadius = o.focalLength / (2 * o.fstop);
        c.focalDistance = o.focalDistance;
    }
    c.crop.x0 = std::clamp(int(std::ceil(o.xres * o.cropWindow[0])), 0, o.xres);
    c.crop.x1 = std::clamp(int(std::ceil(o.xres * o.cropWindow[1])), 0, o.xres);
    c.crop.y0 = std::clamp(int(std::ceil(o.yres * o.cropWindow[2])), 0, o.yres);
    c.crop.y1 = std::clamp(int(std::ceil(o.yres * o.cropWindow[3])), 0, o.yres);
    return c;
}

}  // namespace penumbra
