#include "shading/rsl/preprocess.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <set>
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
        size_t from = line.find_first_not_of(" \t");  // mcpp indents some messages
        pos->file = line.substr(from, colon - from);
        pos->line = std::atoi(line.c_str() + colon + 1);
        pos->column = 1;
        *message = line.substr(line.find("error: ", e) + 7);
        return true;
    }
    return false;
}

// libmcpp overruns its line buffer on a line of about 64 K characters (backslash continuations
// joined) and aborts the process: such a line is an error here first, in the file and in what
// it includes (as far as its #include lines name files that exist).
constexpr size_t kMaxLine = 32768;

void checkLineLengths(const std::filesystem::path &file, const PreprocessOptions &options,
                      std::set<std::string> &seen, int depth) {
    namespace fs = std::filesystem;
    std::error_code ec;
    fs::path canonical = fs::weakly_canonical(file, ec);
    if (depth > 64 || !seen.insert(ec ? file.string() : canonical.string()).second) return;
    std::ifstream in(file);
    std::string logical;
    int line = 0, start = 1;
    for (std::string s; std::getline(in, s);) {
        ++line;
        if (logical.empty()) start = line;
        logical += s;
        if (logical.size() >= kMaxLine)
            throw CompileError(SourcePos{file.string(), start, 1},
                               "a line longer than " + std::to_string(kMaxLine) + " characters");
        if (!s.empty() && s.back() == '\\') continue;
        size_t h = logical.find_first_not_of(" \t");
        size_t i = h == std::string::npos || logical[h] != '#' ? std::string::npos
                                                               : logical.find("include", h);
        size_t q = i == std::string::npos ? i : logical.find_first_of("\"<", i);
        size_t e = q == std::string::npos ? q : logical.find(logical[q] == '"' ? '"' : '>', q + 1);
        if (e != std::string::npos) {
            std::string name = logical.substr(q + 1, e - q - 1);
            std::vector<fs::path> candidates = {file.parent_path() / name};
            for (const std::string &d : options.includeDirs)
                candidates.push_back(fs::path(d) / name);
            for (const fs::path &c : candidates)
                if (fs::is_regular_file(c, ec)) {
                    checkLineLengths(c, options, seen, depth + 1);
                    break;
                }
        }
        logical.clear();
    }
}

}  // namespace

std::string preprocess(const std::string &path, const PreprocessOptions &options) {
    {
        std::ifstream probe(path);
        if (!probe) throw CompileError(SourcePos{path, 0, 0}, "cannot read \"" + path + "\"");
    }
    std::set<std::string> seen;
    checkLineLengths(path, options, seen, 0);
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
        // mcpp says: Can't open include file "name"
        if (size_t q = message.find('"');
            message.find("Can't open include file") != std::string::npos && q != std::string::npos)
            message = "include file not found: " + message.substr(q);
        throw CompileError(pos, message);
    }
    if (rc != 0) throw CompileError(SourcePos{path, 0, 0}, "preprocessing failed: " + errors);
    return text;
}

}  // namespace penumbra::rsl
