#include "shading/rsl/lighting.h"

#include <algorithm>
#include <sstream>

#include "shading/batch.h"
#include "shading/context.h"
#include "shading/illuminance.h"

namespace penumbra::rsl {

void ensureLights(Exec &x) {
    LightCache &c = *x.lights;
    if (c.ready) return;
    c.ready = true;
    const ShadingBatch &b = *x.batch;
    const size_t n = size_t(b.size);
    c.ambient.assign(n, Color(0.0f));
    int total = 0;
    for (const LightShader *light : x.ctx->lights.lights)
        if (!light->isAmbient()) total += std::max(1, light->sampleCount(b));
    c.samples = total;
    c.L.assign(n * size_t(total), Vec3(0.0f));
    c.Cl.assign(c.L.size(), Color(0.0f));
    c.lightOf.clear();
    size_t at = 0;
    const auto &lights = x.ctx->lights.lights;
    c.messages.assign(lights.size(), {});
    c.nonDiffuse.assign(lights.size(), {});
    c.nonSpecular.assign(lights.size(), {});
    // Where a light's __nondiffuse or __nonspecular flag is set, per point.
    auto flags = [&](size_t l, const char *name, std::vector<uint8_t> &out) {
        for (const LightMessage &m : c.messages[l])
            if (m.name == name && m.components == 1) {
                out.resize(n);
                for (size_t i = 0; i < n; ++i) out[i] = m.values[i] != 0;
            }
    };
    for (size_t l = 0; l < lights.size(); ++l) {
        const LightShader *light = lights[l];
        const int samples = std::max(1, light->sampleCount(b));
        if (light->isAmbient()) {
            c.ambientL.assign(n * size_t(samples), Vec3(0.0f));
            c.ambientCl.assign(c.ambientL.size(), Color(0.0f));
            light->illuminate(b, *x.ctx, c.ambientL.data(), c.ambientCl.data());
            for (size_t k = 0; k < c.ambientCl.size(); ++k) c.ambient[k % n] += c.ambientCl[k];
            continue;
        }
        light->illuminate(b, *x.ctx, c.L.data() + at, c.Cl.data() + at);
        // Every parameter only for a surface that asks for one (lightsource()).
        light->messages(int(n), x.program->usesLightsource, c.messages[l]);
        flags(l, "__nondiffuse", c.nonDiffuse[l]);
        flags(l, "__nonspecular", c.nonSpecular[l]);
        for (int k = 0; k < samples; ++k) c.lightOf.push_back(int(l));
        at += n * size_t(samples);
    }
    c.Ln.resize(c.L.size());
    for (size_t k = 0; k < c.L.size(); ++k) c.Ln[k] = safeNormalize(c.L[k]);
}

const LightMessage *lightMessage(const LightCache &c, int k, const std::string &name) {
    if (k < 0 || size_t(k) >= c.lightOf.size()) return nullptr;
    for (const LightMessage &m : c.messages[size_t(c.lightOf[size_t(k)])])
        if (m.name == name) return &m;
    return nullptr;
}

bool categoryMatches(const std::string &filter, const std::string &category) {
    if (filter.empty()) return true;
    std::vector<std::string> have;
    std::stringstream cs(category);
    for (std::string w; std::getline(cs, w, ',');) have.push_back(w);
    auto has = [&](const std::string &w) {
        return std::find(have.begin(), have.end(), w) != have.end();
    };
    std::stringstream fs(filter);
    for (std::string w; std::getline(fs, w, ',');) {
        if (w.empty()) continue;
        if (w[0] == '-') {
            if (has(w.substr(1))) return false;
        } else if (!has(w)) {
            return false;
        }
    }
    return true;
}

namespace {

// Lanes of `entry` inside the cone about `axis` of half-angle `angle` seen along L.
void coneMask(Exec &x, const Mask &entry, int axisReg, int angleReg, bool flip) {
    x.mask = entry;
    if (axisReg < 0) return;
    Arg axis = x.arg(axisReg), angle = x.arg(angleReg), L = x.arg(x.regL);
    for (int i = 0; i < x.n; ++i) {
        if (!x.mask.on[size_t(i)]) continue;
        Vec3 l = triple(L, i), a = triple(axis, i);
        float ll = glm::length(l), la = glm::length(a);
        float cosA = ll > 0 && la > 0 ? glm::dot(l, a) / (ll * la) * (flip ? -1.0f : 1.0f) : 1.0f;
        if (cosA < std::cos(std::min(angle(0, i), float(M_PI)))) x.mask.on[size_t(i)] = 0;
    }
    x.mask.recount();
}

void illuminance(Exec &x, const Node &node,
                 const std::function<void(const std::vector<Node> &)> &body) {
    ensureLights(x);
    const LightCache &c = *x.lights;
    const Mask entry = x.mask;
    const std::string filter = node.args[0] >= 0 ? x.str(node.args[0]) : std::string();
    Arg L = x.arg(x.regL), Cl = x.arg(x.regCl);
    const size_t n = size_t(x.n);
    // Whether each light passes the filter, decided once (an area light has many samples).
    std::vector<char> passes(x.ctx->lights.lights.size(), 1);
    if (!filter.empty())
        for (size_t l = 0; l < passes.size(); ++l)
            passes[l] = categoryMatches(filter, x.ctx->lights.lights[l]->category());
    for (int k = 0; k < c.samples; ++k) {
        if (!passes[size_t(c.lightOf[size_t(k)])]) continue;
        x.mask = entry;
        forLanes(x, true, [&](int i) {
            setTriple(L, i, c.L[size_t(k) * n + size_t(i)]);
            const Color &col = c.Cl[size_t(k) * n + size_t(i)];
            setTriple(Cl, i, Vec3(col.x, col.y, col.z));
        });
        coneMask(x, entry, node.args[2], node.args[3], false);
        x.lightSample = k;
        if (x.mask.count > 0) body(node.a);
    }
    x.lightSample = -1;
    x.mask = entry;
}

void illuminate(Exec &x, const Node &node,
                const std::function<void(const std::vector<Node> &)> &body) {
    const Mask entry = x.mask;
    Arg L = x.arg(x.regL);
    int ps = x.program->findGlobal("Ps");
    if (node.kind == NodeKind::Illuminate) {
        Arg from = x.arg(node.args[1]);
        if (ps < 0) {  // the body reads no Ps: the surface points are P's
            ps = x.program->findGlobal("P");
        }
        if (ps >= 0) {
            Arg P = x.arg(ps);
            forLanes(x, true, [&](int i) { setTriple(L, i, triple(P, i) - triple(from, i)); });
        }
        coneMask(x, entry, node.args[2], node.args[3], false);
    } else {
        if (node.args[2] >= 0) {
            Arg axis = x.arg(node.args[2]);
            forLanes(x, true, [&](int i) { setTriple(L, i, triple(axis, i)); });
        }
        x.mask = entry;
    }
    if (x.mask.count > 0) body(node.a);
    x.mask = entry;
}

}  // namespace

void runLighting(Exec &x, const Node &node,
                 const std::function<void(const std::vector<Node> &)> &body) {
    if (node.kind == NodeKind::Illuminance)
        illuminance(x, node, body);
    else
        illuminate(x, node, body);
}

}  // namespace penumbra::rsl
