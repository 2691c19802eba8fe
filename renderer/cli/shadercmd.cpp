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
    "usage: penumbra shader [--info] [--time] [-I DIR] [-D NAME[=VALUE]] FILE.sl ...\n"
    "  Compiles each file and reports; exits 1 on any error.\n"
    "  --info  each shader's type, name and parameters (type, storage, default)\n"
    "  --time  the compile time of each file\n";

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
        if (a == "--info")
            info = true;
        else if (a == "--time")
            timing = true;
        else if (a == "-I" && i + 1 < argc)
            options.includeDirs.push_back(argv[++i]);
        else if (a.rfind("-I", 0) == 0 && a.size() > 2)
            options.includeDirs.push_back(a.substr(2));
        else if (a == "-D" && i + 1 < argc)
            options.defines.push_back(argv[++i]);
        else if (a.rfind("-D", 0) == 0 && a.size() > 2)
            options.defines.push_back(a.substr(2));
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
            double ms =
                std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0)
                    .count();
            for (const rsl::FunctionDef *d : rsl::shadersIn(source->unit())) {
                auto program = source->program(d->name);
                if (!info) continue;
                std::printf("%s \"%s\"\n", rsl::shaderKindName(d->kind), d->name.c_str());
                for (const rsl::Parameter &p : program->params) {
                    bool varying = program->regs[size_t(p.reg)].varying;
                    std::printf("    \"%s\" \"%s%s %s\"\n        Default value: %s\n",
                                p.name.c_str(), p.output ? "output " : "",
                                varying ? "varying" : "uniform", rsl::typeName(p.type).c_str(),
                                rsl::defaultText(*program, p).c_str());
                }
            }
            if (timing)
                std::printf("%s: compiled in %.2f ms\n", file.c_str(), ms);
            else if (!info)
                std::printf("%s: ok\n", file.c_str());
        } catch (const rsl::CompileError &e) {
            std::fprintf(stderr, "%s\n", e.withSource().c_str());
            status = 1;
        }
    }
    return status;
}

}  // namespace penumbra
