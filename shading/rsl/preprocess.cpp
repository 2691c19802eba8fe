#include "shading/rsl/preprocess.h"

#include <cstdlib>
#include <fstream>
#include <mutex>
#include <sstream>

extern "C" {
#include <mcpp_lib.h>
}

#include "shading/rsl/lexer.h"

namespace penumbra::rsl {

namespace {

// "file:12: error: message" as mcpp writes it (warnings are left out).
bool firstError(const std::string &text, SourcePos *pos, std::string *message) {
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) {
        size_t e = line.find(": error: ");
        if (e == std::string::npos) e = line.find(": fatal error: ");
        if (e == std::string::npos) continue;
        size_t colon = line.rfind(':', e - 1);
        if (colon == std::string::npos || colon == 0) continue;
        pos->file = line.substr(0, colon);
        pos->line = std::atoi(line.c_str() + colon + 1);
        pos->column = 1;
        *message = line.substr(line.find("error: ", e) + 7);
        return true;
    }
    return false;
}

}  // namespace

std::string preprocess(const std::string &path, const PreprocessOptions &options) {
    {
        std::ifstream probe(path);
        if (!probe) throw CompileError(SourcePos{path, 0, 0}, "cannot read \"" + path + "\"");
    }
    // libmcpp keeps its state in globals: one run at a time.
    static std::mutex mutex;
    std::lock_guard lock(mutex);
    std::vector<std::string> args = {"mcpp", "-I-", "-DPENUMBRA=1", "-D__PENUMBRA__=1"};
    for (const std::string &d : options.includeDirs) args.push_back("-I" + d);
    for (const std::string &d : options.defines) args.push_back("-D" + d);
    args.push_back(path);
    std::vector<char *> argv;
    for (std::string &a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    // (Each call frees and resets the previous run's buffers; turning them off frees them
    // without forgetting them, so it is never done.)
    mcpp_use_mem_buffers(1);
    int rc = mcpp_lib_main(int(argv.size()) - 1, argv.data());
    const char *out = mcpp_get_mem_buffer(OUT);
    const char *err = mcpp_get_mem_buffer(ERR);
    std::string text = out ? out : "", errors = err ? err : "";
    SourcePos pos;
    std::string message;
    if (firstError(errors, &pos, &message)) {
        if (message.find("Can't open include file") != std::string::npos)
            message = "include file not found: " + message.substr(message.find('"') == std::string::npos ? 0 : message.find('"'));
        throw CompileError(pos, message);
    }
    if (rc != 0) throw CompileError(SourcePos{path, 0, 0}, "preprocessing failed: " + errors);
    return text;
}

}  // namespace penumbra::rsl
