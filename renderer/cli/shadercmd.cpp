#include "renderer/cli/shadercmd.h"

#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "shading/rsl/compiler.h"
#include "shading/rsl/lexer.h"
#include "shading/rsl/library.h"

namespace penumbra {

namespace {

const char *kUsage =
    "usage: penumbra shader [--info] [-I DIR] [-D NAME[=VALUE]] FILE.sl ...\n"
    "  Compiles each file and reports; exits 1 on any error.\n"
    "  --info  each shader's type, name and parameters (type, storage, default)\n"
    "  --time  the compile time of each file\n";

std::string defaultText(const rsl::Program &p, const rsl::Parameter &param) {
    const rsl::Register &r = p.regs[size_t(param.reg)];
    if (param.type.base == rsl::Base::String)
        return r.strings.empty() ? "\"\"" : "\"" + r.strings[0] + "\"";
    if (!param.init.empty() && r.init.empty()) return "(computed)";
    // A default that folded to constants sits in the copy's source register.
    std::vector<float> v = r.init;
    if (v.empty() && !param.init.empty()) {
        const rsl::Node &n = param.init.back();
        if (n.kind == rsl::NodeKind::Op && !n.op.args.empty())
            v = p.regs[size_t(n.op.args[0])].init;
    }
    if (v.empty()) return "(computed)";
    std::string s;
    int count = param.type.slots();
    if (int(v.size()) == 1 && count > 1) v.assign(size_t(count), v[0]);
    if (count > 1) s += "[";
    for (int k = 0; k < count && k < int(v.size()); ++k) {
        char buf[32];
        std::snprintf(buf, sizeof buf, "%g", v[size_t(k)]);
        if (k) s += ' ';
        s += buf;
    }
    if (count > 1) s += "]";
    return s;
}

}  // namespace

int shaderCommand(int argc, char **argv) {
    rsl::PreprocessOptions options;
    std::vector<std::string> files;
    bool info = false, timing = false;
    for (int i = 0; i < argc; ++i) {
        std::string a = argv[i];
        if (a == "--help" || a == "-h") {
            std::fputs(kUsage, stdout);
            return 0;
        }
        if (a == "--info") info = true;
        else if (a == "--time") timing = true;
        else if (a == "-I" && i + 1 < argc) options.includeDirs.push_back(argv[++i]);
        else if (a.rfind("-I", 0) == 0 && a.size() > 2) options.includeDirs.push_back(a.substr(2));
        else if (a == "-D" && i + 1 < argc) options.defines.push_back(argv[++i]);
        else if (a.rfind("-D", 0) == 0 && a.size() > 2) options.defines.push_back(a.substr(2));
        else if (!a.empty() && a[0] == '-') {
            std::fprintf(stderr, "penumbra shader: unknown option %s\n%s", a.c_str(), kUsage);
            return 2;
        } else {
            files.push_back(a);
        }
    }
    if (files.empty()) {
        std::fputs(kUsage, stderr);
        return 2;
    }
    int status = 0;
    for (const std::string &file : files) {
        rsl::ShaderLibrary library;
        auto t0 = std::chrono::steady_clock::now();
        try {
            auto source = library.load(file, options);
            double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
            for (const rsl::FunctionDef *d : rsl::shadersIn(source->unit())) {
                auto program = source->program(d->name);
                if (!info) continue;
                std::printf("%s \"%s\"\n", rsl::shaderKindName(d->kind), d->name.c_str());
                for (const rsl::Parameter &p : program->params) {
                    const rsl::Register &r = program->regs[size_t(p.reg)];
                    std::printf("    \"%s\" \"%s%s %s\"\n        Default value: %s\n", p.name.c_str(),
                                p.output ? "output " : "", r.varying ? "varying" : "uniform",
                                rsl::typeName(p.type).c_str(), defaultText(*program, p).c_str());
                }
            }
            if (timing) std::printf("%s: compiled in %.2f ms\n", file.c_str(), ms);
            else if (!info) std::printf("%s: ok\n", file.c_str());
        } catch (const rsl::CompileError &e) {
            std::fprintf(stderr, "%s\n", e.withSource().c_str());
            status = 1;
        }
    }
    return status;
}

}  // namespace penumbra
