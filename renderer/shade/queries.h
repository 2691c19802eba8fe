// The renderer's answers to a shader's attribute() and option() queries, from the attributes of
// the batch being shaded and the frame's options (PRMan's names).
#pragma once

#include <string>
#include <vector>

#include "renderer/scene/attributes.h"
#include "renderer/scene/options.h"
#include "shading/context.h"

namespace penumbra {

class ShadingQueries : public RendererQueries {
  public:
    ShadingQueries(const Attributes &attributes, const Options *options)
        : attributes_(attributes), options_(options) {}
    // "identifier:name", "ShadingRate", "Sides", "Matte", "GeometricApproximation:motionfactor"
    // and ":focusfactor", "displacementbound:sphere" (0: no displacement yet), "user:NAME".
    bool attribute(const std::string &name, std::vector<float> &floats,
                   std::string &text) const override;
    // "Format" (x and y resolution, pixel aspect), "FrameAspectRatio", "CropWindow", "Clipping",
    // "Shutter", "DepthOfField" (fstop, focal length, focal distance), "user:NAME".
    bool option(const std::string &name, std::vector<float> &floats,
                std::string &text) const override;

  private:
    const Attributes &attributes_;
    const Options *options_;
};

}  // namespace penumbra
