// The shading language's lighting: illuminance in surfaces over the lights that shine on the
// batch, illuminate and solar in light shaders, and the light samples the lighting functions
// (ambient, diffuse, specular...) share within one run.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "shading/light.h"
#include "shading/rsl/exec.h"

namespace penumbra::rsl {

// Every light sample at every point, made once per run on first use: sample k of point i at
// [k * n + i], L from the point toward the light (not normalised), Cl arriving there.
struct LightCache {
    bool ready = false;
    std::vector<Color> ambient;
    std::vector<Vec3> L, Ln;  // and normalised, as every lighting function wants it
    std::vector<Color> Cl;
    std::vector<Vec3> ambientL;  // an ambient light's samples, summed into `ambient`
    std::vector<Color> ambientCl;
    std::vector<int> lightOf;  // per sample: the light's index in the context's list
    int samples = 0;
    // Per light of the context's list: its parameters' values (lightsource()), and the points
    // where its __nondiffuse or __nonspecular is set (empty: none), which diffuse() and
    // specular() skip as PRMan's do.
    std::vector<std::vector<LightMessage>> messages;
    std::vector<std::vector<uint8_t>> nonDiffuse, nonSpecular;
};

// The value of message `name` from light sample k's light at point i, or null.
const LightMessage *lightMessage(const LightCache &c, int k, const std::string &name);

void ensureLights(Exec &x);

// Runs an illuminance, illuminate or solar node: `body` runs once per light sample (surfaces)
// or once (lights) on the points the cone admits.
void runLighting(Exec &x, const Node &node,
                 const std::function<void(const std::vector<Node> &)> &body);

// Whether a light of `category` (a comma-separated list) passes an illuminance's filter ("",
// "name", or "-name" to exclude; several separated by commas).
bool categoryMatches(const std::string &filter, const std::string &category);

}  // namespace penumbra::rsl
