#include "shading/rsl/rslshader.h"

#include <cmath>

#include "renderer/util/perthread.h"
#include "shading/batch.h"
#include "shading/context.h"
#include "shading/illuminance.h"
#include "shading/rsl/compiler.h"
#include "shading/rsl/exec.h"
#include "shading/rsl/lighting.h"

namespace penumbra::rsl {

ShaderSource::ShaderSource(TranslationUnit unit, std::string path, uint64_t hash)
    : unit_(std::move(unit)), path_(std::move(path)), hash_(hash) {}

std::shared_ptr<const Program> ShaderSource::program(const std::string &name,
                                                     const std::set<std::string> &varying) const {
    std::lock_guard lock(mutex_);
    auto key = std::make_pair(name, varying);
    auto it = programs_.find(key);
    if (it != programs_.end()) return it->second;
    CompileOptions options;
    options.varyingParams = varying;
    auto p = compile(unit_, name, options);
    programs_[key] = p;
    return p;
}

namespace {

// The floats a RIB value gives for a parameter of type t, or false when the types disagree.
bool acceptsDecl(const Type &t, const VarDecl &d) {
    switch (t.base) {
        case Base::Float:
            return d.type == VarType::Float || d.type == VarType::Integer;
        case Base::String:
            return d.type == VarType::String;
        case Base::Color:
            return d.type == VarType::Color;
        case Base::Point:
        case Base::Vector:
        case Base::Normal:
            return d.type == VarType::Point || d.type == VarType::Vector ||
                   d.type == VarType::Normal || d.type == VarType::HPoint;
        case Base::Matrix:
            return d.type == VarType::Matrix;
        default:
            return false;
    }
}

}  // namespace

std::vector<BoundParam> bindParams(const Program &program, const ParamList &params,
                                   std::vector<std::string> *problems) {
    std::vector<BoundParam> out;
    for (const Param &p : params.params) {
        int index = -1;
        for (size_t k = 0; k < program.params.size(); ++k)
            if (program.params[k].name == p.name) index = int(k);
        if (index < 0) {
            if (problems)
                problems->push_back("shader \"" + program.name + "\" has no parameter \"" + p.name +
                                    "\"; ignored");
            continue;
        }
        const Type &t = program.params[size_t(index)].type;
        bool ok = p.declared ? acceptsDecl(t, p.decl) : true;
        int want = t.slots();
        size_t have = t.base == Base::String ? p.strings.size() : p.floats.size();
        if (!p.declared && t.base != Base::String && have == 1 && want > 1) ok = true;
        if (t.base == Base::String ? have < 1 : (have < size_t(want) && have != 1)) ok = false;
        if (!ok) {
            if (problems)
                problems->push_back("parameter \"" + p.name + "\" of shader \"" + program.name +
                                    "\" is a " + typeName(t) +
                                    "; the value given does not fit, "
                                    "ignored");
            continue;
        }
        BoundParam b;
        b.param = index;
        if (t.base == Base::String) {
            b.strings = p.strings;
        } else if (have == 1 && want > 1) {
            b.floats.assign(size_t(want), p.floats[0]);
        } else {
            // An hpoint gives four numbers a point: divide by w.
            if (p.declared && p.decl.type == VarType::HPoint && want == 3 && p.floats.size() >= 4) {
                float w = p.floats[3] != 0 ? p.floats[3] : 1;
                b.floats = {p.floats[0] / w, p.floats[1] / w, p.floats[2] / w};
            } else {
                b.floats.assign(p.floats.begin(), p.floats.begin() + want);
            }
        }
        out.push_back(std::move(b));
    }
    return out;
}

namespace {

// A register's component c of point i (planar storage) from an AoS source of `comps`.
void fillVarying(Exec &x, int reg, const float *src, int comps) {
    const int n = x.n, slots = x.slots(reg);
    float *d = x.ptr(reg);
    if (!x.varying(reg)) {
        for (int c = 0; c < slots && c < comps; ++c) d[c] = src[c];
        return;
    }
    for (int c = 0; c < slots && c < comps; ++c)
        for (int i = 0; i < n; ++i)
            d[size_t(c) * n + size_t(i)] = src[size_t(i) * comps + size_t(c)];
}

void fillUniform(Exec &x, int reg, const float *value, int count) {
    const int n = x.n, stride = x.stride(reg);
    float *d = x.ptr(reg);
    for (int c = 0; c < count && c < x.slots(reg); ++c)
        std::fill(d + size_t(c) * stride, d + size_t(c) * stride + (x.varying(reg) ? n : 1),
                  value[c]);
}

void fillScalar(Exec &x, int reg, const float *src) {
    if (!src) return;
    float *d = x.ptr(reg);
    if (x.varying(reg))
        std::copy(src, src + x.n, d);
    else
        d[0] = src[0];
}

// The parametric step between a grid's neighbours (du, dv), or 0 for ray hits.
void fillStep(Exec &x, int reg, const ShadingBatch &b, bool alongU) {
    float *d = x.ptr(reg);
    const float *p = alongU ? b.u : b.v;
    if (!p || b.gridNu <= 0 || !x.varying(reg)) {
        std::fill(d, d + (x.varying(reg) ? x.n : 1), 0.0f);
        return;
    }
    const int row = b.gridNu + 1;
    for (int i = 0; i < x.n; ++i) {
        int iu = i % row, iv = (i / row) % (b.gridNv + 1);  // within its grid
        float step;
        if (alongU)
            step = iu < b.gridNu ? p[i + 1] - p[i] : p[i] - p[i - 1];
        else
            step = b.gridNv == 0 ? 0 : iv < b.gridNv ? p[i + row] - p[i] : p[i] - p[i - row];
        d[i] = std::fabs(step);
    }
}

// Binds the globals the program reads from the batch; Ci and Oi start black and Os.
void bindGlobals(Exec &x, const Program &prog, const ShadingBatch &b, const ShadingContext &ctx) {
    for (const GlobalBinding &g : prog.globals) {
        int r = g.reg;
        auto vec = [&](const Vec3 *v) {
            if (v) fillVarying(x, r, &v->x, 3);
        };
        auto uniform = [&](float f) { fillUniform(x, r, &f, 1); };
        switch (g.input) {
            case GlobalInput::None:
                break;
            case GlobalInput::P:
                vec(b.P);
                break;
            case GlobalInput::N:
                vec(b.N);
                break;
            case GlobalInput::Ng:
                vec(b.Ng);
                break;
            case GlobalInput::I:
                vec(b.I);
                break;
            case GlobalInput::dPdu:
                vec(b.dPdu);
                break;
            case GlobalInput::dPdv:
                vec(b.dPdv);
                break;
            case GlobalInput::Cs:
                vec(b.Cs);
                break;
            case GlobalInput::Os:
                vec(b.Os);
                break;
            case GlobalInput::u:
                fillScalar(x, r, b.u);
                break;
            case GlobalInput::v:
                fillScalar(x, r, b.v);
                break;
            case GlobalInput::s:
                fillScalar(x, r, b.s);
                break;
            case GlobalInput::t:
                fillScalar(x, r, b.t);
                break;
            case GlobalInput::du:
                fillStep(x, r, b, true);
                break;
            case GlobalInput::dv:
                fillStep(x, r, b, false);
                break;
            case GlobalInput::E: {
                Vec3 e = ctx.spaces ? ctx.spaces->eye : Vec3(0.0f);
                fillUniform(x, r, &e.x, 3);
                break;
            }
            case GlobalInput::time:
                if (b.time)
                    fillScalar(x, r, b.time);
                else
                    uniform(b.shadingTime);
                break;
            case GlobalInput::dtime:
                uniform(ctx.shutterClose - ctx.shutterOpen);
                break;
            case GlobalInput::ncomps:
                uniform(3);
                break;
            case GlobalInput::alpha:
                uniform(1);
                break;
        }
    }
}

// Writes the instance's values (`given[k]`: parameter k's, or null to run its default), then
// the primitive variables of the same name over them (`vars`: the surface's, or none).
void bindParameters(Exec &x, const Program &prog, const std::vector<const BoundParam *> &given,
                    const std::vector<BatchVar> *vars, const Mat4 *worldFromShader) {
    for (size_t k = 0; k < prog.params.size(); ++k) {
        const Parameter &p = prog.params[k];
        const BoundParam *g = given[k];
        if (!g) {
            execute(x, p.init);
            x.mask.setAll(x.n);
        } else if (p.type.base == Base::String) {
            auto &s = x.strings[size_t(p.reg)];
            for (size_t e = 0; e < s.size() && e < g->strings.size(); ++e) s[e] = g->strings[e];
        } else if (p.type.isPointLike() && worldFromShader) {
            // RIB values of geometric parameters are in the shader's space.
            Vec3 v(g->floats[0], g->floats[1], g->floats[2]);
            Vec3 w = p.type.base == Base::Point ? transformPoint(*worldFromShader, v)
                     : p.type.base == Base::Vector
                         ? transformVector(*worldFromShader, v)
                         : transformNormal(glm::transpose(glm::inverse(*worldFromShader)), v);
            fillUniform(x, p.reg, &w.x, 3);
        } else {
            fillUniform(x, p.reg, g->floats.data(), int(g->floats.size()));
        }
        if (vars && x.varying(p.reg) && p.type.base != Base::String)
            for (const BatchVar &v : *vars)
                if (v.name == p.name && v.components == p.type.slots())
                    fillVarying(x, p.reg, v.data, v.components);
    }
}

// The parameters a batch's primitive variables make varying, beyond those the program has.
std::set<std::string> varyingOverrides(const Program &prog, const ShadingBatch &b) {
    std::set<std::string> out;
    for (const Parameter &p : prog.params)
        if (!prog.regs[size_t(p.reg)].varying && p.type.base != Base::String)
            if (const BatchVar *v = b.findVar(p.name); v && v->components == p.type.slots())
                out.insert(p.name);
    return out;
}

struct RunScratch {
    Exec exec;
    LightCache lights;
    std::vector<std::string> warnings;
    // Programs with parameters made varying, as this thread last asked the source for them.
    std::map<std::set<std::string>, std::shared_ptr<const Program>> variants;
};

class RslShaderBase {
  public:
    RslShaderBase(std::shared_ptr<const ShaderSource> source,
                  std::shared_ptr<const Program> program, std::vector<BoundParam> params,
                  Diagnostics *diagnostics, SourceLocation where)
        : source_(std::move(source)),
          program_(std::move(program)),
          params_(std::move(params)),
          given_(program_->params.size(), nullptr),
          diagnostics_(diagnostics),
          where_(std::move(where)) {
        // Every variant of the program has the same parameters in the same order.
        for (const BoundParam &p : params_) given_[size_t(p.param)] = &p;
    }

  protected:
    // The program for this batch: the instance's own, or a variant with more varying params.
    std::shared_ptr<const Program> programFor(const ShadingBatch &b) const {
        if (b.vars.empty()) return program_;
        std::set<std::string> extra = varyingOverrides(*program_, b);
        if (extra.empty()) return program_;
        auto &variants = scratch_.local().variants;
        auto it = variants.find(extra);
        if (it != variants.end()) return it->second;
        return variants[extra] = source_->program(program_->name, extra);
    }

    // Runs the program over the batch in the given spaces, with the batch's primitive variables
    // or without; the result stays in the returned scratch's registers.
    RunScratch &run(const Program &prog, const ShadingBatch &b, const ShadingContext &ctx,
                    const Mat4 *worldFromObject, const Mat4 *worldFromShader, bool primvars) const {
        RunScratch &s = scratch_.local();
        Exec &x = s.exec;
        prepare(x, prog, b.size);
        x.batch = &b;
        x.ctx = &ctx;
        s.lights.ready = false;
        x.lights = &s.lights;
        x.gridNu = b.gridNu, x.gridNv = b.gridNv;
        x.loopLimit = ctx.shaderLoopLimit;
        x.worldFromObject = worldFromObject, x.worldFromShader = worldFromShader;
        x.regL = prog.findGlobal("L");
        x.regCl = prog.findGlobal("Cl");
        s.warnings.clear();
        x.warnings = &s.warnings;
        bindGlobals(x, prog, b, ctx);
        bindParameters(x, prog, given_, primvars ? &b.vars : nullptr, worldFromShader);
        x.mask.setAll(b.size);
        execute(x, prog.body);
        if (diagnostics_)
            for (const std::string &w : s.warnings)
                diagnostics_->warningOnce("rsl:" + w, where_, w);
        return s;
    }

    // Register r's point i as a colour.
    static Color colorAt(Exec &x, int r, int i) {
        Arg a = x.arg(r);
        return Color(a(0, i), a(1, i), a(2, i));
    }

    std::shared_ptr<const ShaderSource> source_;
    std::shared_ptr<const Program> program_;
    std::vector<BoundParam> params_;
    std::vector<const BoundParam *> given_;  // by parameter index
    Diagnostics *diagnostics_;
    SourceLocation where_;
    mutable PerThread<RunScratch> scratch_;
};

class RslSurface : public SurfaceShader, RslShaderBase {
  public:
    using RslShaderBase::RslShaderBase;

    void shade(ShadingBatch &b, const ShadingContext &ctx) const override {
        auto prog = programFor(b);
        // A surface's shader space is its object space (Surface sets no space of its own here).
        RunScratch &s = run(*prog, b, ctx, b.worldFromObject, b.worldFromObject, true);
        Exec &x = s.exec;
        int ci = prog->findGlobal("Ci"), oi = prog->findGlobal("Oi");
        uint64_t dropped = 0;
        for (int i = 0; i < b.size; ++i) {
            Color C = ci >= 0 ? colorAt(x, ci, i) : Color(0.0f);
            Color O = oi >= 0 ? colorAt(x, oi, i) : b.Os[i];
            // A NaN or Inf never reaches a pixel: the point is dropped (transparent, black).
            if (!std::isfinite(C.x + C.y + C.z + O.x + O.y + O.z)) {
                C = O = Color(0.0f);
                ++dropped;
            }
            b.Ci[i] = C, b.Oi[i] = O;
        }
        if (dropped && ctx.counts) ctx.counts->local().nanPoints[prog->name] += dropped;
        if (dropped && diagnostics_)
            diagnostics_->warningOnce("rsl-nan:" + prog->name, where_,
                                      "shader \"" + prog->name + "\" (" + source_->path() +
                                          ") gave NaN or Inf: those points are dropped");
        if (b.outputs)
            for (const Parameter &p : prog->params) {
                if (!p.output || p.type.base == Base::String || p.type.isArray()) continue;
                BatchOutput out;
                out.name = p.name;
                out.components = p.type.components();
                out.data.resize(size_t(b.size) * size_t(out.components));
                Arg a = x.arg(p.reg);
                for (int i = 0; i < b.size; ++i)
                    for (int c = 0; c < out.components; ++c)
                        out.data[size_t(i) * size_t(out.components) + size_t(c)] = a(c, i);
                b.outputs->push_back(std::move(out));
            }
    }
    bool readsTextures() const override { return program_->readsTextures; }
    bool takesDerivatives() const override { return program_->usesDerivatives; }
};

class RslLight : public LightShader, RslShaderBase {
  public:
    RslLight(std::shared_ptr<const ShaderSource> source, std::shared_ptr<const Program> program,
             std::vector<BoundParam> params, const Mat4 &worldFromLight, Diagnostics *diagnostics,
             SourceLocation where)
        : RslShaderBase(std::move(source), std::move(program), std::move(params), diagnostics,
                        std::move(where)),
          worldFromLight_(worldFromLight) {
        category_ = program_->category;
        for (const BoundParam &p : params_)
            if (program_->params[size_t(p.param)].name == "__category" && !p.strings.empty())
                category_ = p.strings[0];
    }
    bool isAmbient() const override { return !program_->hasIlluminate; }
    const std::string &category() const override { return category_; }

    // The light runs on the surface's points, in its own space, without the surface's
    // primitive variables.
    void illuminate(const ShadingBatch &b, const ShadingContext &ctx, Vec3 *L,
                    Color *Cl) const override {
        RunScratch &s = run(*program_, b, ctx, &worldFromLight_, &worldFromLight_, false);
        Exec &x = s.exec;
        int lr = program_->findGlobal("L"), cr = program_->findGlobal("Cl");
        if (cr < 0) {
            std::fill(L, L + b.size, Vec3(0.0f));
            std::fill(Cl, Cl + b.size, Color(0.0f));
            return;
        }
        // An ambient light names no L.
        const Arg c = x.arg(cr), l = lr >= 0 ? x.arg(lr) : Arg{};
        for (int i = 0; i < b.size; ++i) {
            Vec3 li = lr >= 0 ? -triple(l, i) : Vec3(0.0f);
            Color ci = triple(c, i);
            // A light's NaN or infinity must not reach a surface: the point gets no light.
            if (!std::isfinite(ci.x + ci.y + ci.z + li.x + li.y + li.z))
                ci = Color(0.0f), li = Vec3(0.0f);
            L[i] = li, Cl[i] = ci;
        }
    }

    // Every parameter but strings and arrays (or only __nondiffuse and __nonspecular), as its
    // last run on this thread left it.
    void messages(int n, bool all, std::vector<LightMessage> &out) const override {
        Exec &x = scratch_.local().exec;
        out.clear();
        if (x.program != program_.get() || x.n != n) return;
        for (const Parameter &p : program_->params) {
            if (p.type.base == Base::String || p.type.isArray()) continue;
            if (!all && p.name != "__nondiffuse" && p.name != "__nonspecular") continue;
            LightMessage m;
            m.name = p.name;
            m.components = p.type.slots();
            m.values.resize(size_t(m.components) * size_t(n));
            Arg a = x.arg(p.reg);
            for (int c = 0; c < m.components; ++c)
                for (int i = 0; i < n; ++i) m.values[size_t(c) * size_t(n) + size_t(i)] = a(c, i);
            out.push_back(std::move(m));
        }
    }

  private:
    Mat4 worldFromLight_;
    std::string category_;
};

}  // namespace

std::shared_ptr<SurfaceShader> makeRslSurface(std::shared_ptr<const ShaderSource> source,
                                              std::shared_ptr<const Program> program,
                                              std::vector<BoundParam> params,
                                              Diagnostics *diagnostics, SourceLocation where) {
    return std::make_shared<RslSurface>(std::move(source), std::move(program), std::move(params),
                                        diagnostics, std::move(where));
}

std::shared_ptr<LightShader> makeRslLight(std::shared_ptr<const ShaderSource> source,
                                          std::shared_ptr<const Program> program,
                                          std::vector<BoundParam> params,
                                          const Mat4 &worldFromLight, Diagnostics *diagnostics,
                                          SourceLocation where) {
    return std::make_shared<RslLight>(std::move(source), std::move(program), std::move(params),
                                      worldFromLight, diagnostics, std::move(where));
}

}  // namespace penumbra::rsl
