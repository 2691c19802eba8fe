// Turns RIB text into Requests and hands each to a handler; follows ReadArchive itself.
// Pipelined, a large file is lexed on a thread of its own while the handler runs on the
// caller's, a few batches of requests ahead; the handler sees the same requests in the same
// order, and an error in either stops both.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "renderer/rib/lexer.h"
#include "renderer/rib/request.h"

namespace penumbra {

class RibParser {
  public:
    using Handler = std::function<void(const Request &)>;
    explicit RibParser(Handler handler) : handler_(std::move(handler)) {}
    // Whether regular files of at least PipelineBytes lex ahead on a second thread.
    void setPipelined(bool on) { pipelined_ = on; }

    void parseFile(const std::string &path, const SourceLocation &from = {"penumbra", 0});
    void parseText(std::string_view text, const std::string &name);
    // ReadArchive: relative to the including file's folder, then the archive search path.
    void readArchive(const std::string &name, const SourceLocation &from,
                     const std::vector<std::string> &searchPath);

    static constexpr int MaxArchiveDepth = 32;
    static constexpr uintmax_t PipelineBytes = 64u << 10;

  private:
    void parse(Lexer &lexer);
    void parsePipelined(Lexer &lexer);
    Handler handler_;
    bool pipelined_ = false;
    std::vector<std::string> stack_;  // files being read, for folder resolution and recursion
};

}  // namespace penumbra
