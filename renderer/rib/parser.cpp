#include "renderer/rib/parser.h"

#include <algorithm>
#include <condition_variable>
#include <deque>
#include <exception>
#include <filesystem>
#include <mutex>
#include <thread>

namespace penumbra {

namespace fs = std::filesystem;

void RibParser::parseFile(const std::string &path, const SourceLocation &from) {
    std::string canonical = fs::weakly_canonical(fs::path(path)).string();
    if (std::find(stack_.begin(), stack_.end(), canonical) != stack_.end())
        throw RibError(from, "recursive ReadArchive of \"" + path + "\"");
    if (int(stack_.size()) >= MaxArchiveDepth)
        throw RibError(from, "ReadArchive nested deeper than " + std::to_string(MaxArchiveDepth));
    Lexer lexer(openRibStream(path, from), path == "-" ? "<stdin>" : path);
    // Only regular files: a pipe's reader could wait forever for input after an error.
    std::error_code ec;
    bool pipelined = pipelined_ && path != "-" && fs::is_regular_file(path, ec) &&
                     fs::file_size(path, ec) >= PipelineBytes && !ec;
    stack_.push_back(canonical);
    try {
        if (pipelined)
            parsePipelined(lexer);
        else
            parse(lexer);
    } catch (...) {
        stack_.pop_back();
        throw;
    }
    stack_.pop_back();
}

void RibParser::readArchive(const std::string &name, const SourceLocation &from,
                            const std::vector<std::string> &searchPath) {
    fs::path p(name);
    std::vector<fs::path> candidates;
    if (p.is_absolute()) {
        candidates.push_back(p);
    } else {
        if (!stack_.empty()) candidates.push_back(fs::path(stack_.back()).parent_path() / p);
        for (const std::string &dir : searchPath) candidates.push_back(fs::path(dir) / p);
        candidates.push_back(p);
    }
    for (const fs::path &c : candidates) {
        std::error_code ec;
        if (fs::is_regular_file(c, ec)) return parseFile(c.string(), from);
    }
    throw RibError(from, "ReadArchive: cannot find \"" + name + "\"");
}

void RibParser::parseText(std::string_view text, const std::string &name) {
    Lexer lexer(text, name);
    parse(lexer);
}

namespace {

// Requests one at a time from a lexer; the token after a request is its successor's name.
class RequestReader {
  public:
    explicit RequestReader(Lexer &lexer) : lexer_(lexer), tok_(lexer.next()) {}

    bool next(Request &req) {
        if (tok_.kind == Token::End) return false;
        if (tok_.kind != Token::Name) {
            throw RibError(lexer_.location(tok_.line), tok_.kind == Token::ArrayEnd
                                                           ? "unbalanced ']'"
                                                           : "expected a request name");
        }
        req.name = std::move(tok_.text);
        req.where = lexer_.location(tok_.line);
        // The values of the request read into `req` before are filled again: their arrays keep
        // their storage (the pipeline's batches of requests come back to be refilled).
        size_t used = 0;
        tok_ = lexer_.next();
        while (tok_.kind != Token::End && tok_.kind != Token::Name) {
            if (used == req.args.size()) req.args.emplace_back();
            RibValue &value = req.args[used++];
            value.numbers.clear();
            value.strings.clear();
            if (tok_.kind == Token::Number) {
                value.kind = RibValue::Number;
                value.numbers.push_back(tok_.number);
            } else if (tok_.kind == Token::String) {
                value.kind = RibValue::String;
                value.strings.push_back(std::move(tok_.text));
            } else if (tok_.kind == Token::ArrayBegin) {
                readArray(value);
            } else {
                throw RibError(lexer_.location(tok_.line), "unbalanced ']'");
            }
            tok_ = lexer_.next();
        }
        req.args.resize(used);
        return true;
    }

  private:
    void readArray(RibValue &value) {
        int startLine = tok_.line;
        bool haveKind = false;
        value.kind = RibValue::NumberArray;
        // Numbers gather in a scratch array, so that each request allocates its own once.
        numbers_.clear();
        while (true) {
            if (value.kind == RibValue::NumberArray) {
                const size_t before = numbers_.size();
                lexer_.appendNumbers(numbers_);
                haveKind |= numbers_.size() > before;
            }
            tok_ = lexer_.next();
            if (tok_.kind == Token::End || tok_.kind == Token::Name ||
                tok_.kind == Token::ArrayBegin)
                throw RibError(lexer_.location(startLine), "unterminated array");
            if (tok_.kind == Token::ArrayEnd) break;
            RibValue::Kind k =
                tok_.kind == Token::Number ? RibValue::NumberArray : RibValue::StringArray;
            if (haveKind && k != value.kind)
                throw RibError(lexer_.location(tok_.line), "array mixes numbers and strings");
            value.kind = k;
            haveKind = true;
            if (tok_.kind == Token::Number)
                numbers_.push_back(tok_.number);
            else
                value.strings.push_back(std::move(tok_.text));
        }
        value.numbers.assign(numbers_.begin(), numbers_.end());
    }

    Lexer &lexer_;
    Token tok_;
    std::vector<double> numbers_;
};

// Batches of requests from the lexing thread to the handling one. Bounded, so that a file is
// never held whole; either side may stop the other.
class RequestChannel {
  public:
    static constexpr size_t MaxBatches = 4, BatchRequests = 256, BatchValues = 1 << 16;

    // False once the handler has stopped: the lexer then stops too.
    bool put(std::vector<Request> &&batch) {
        std::unique_lock lock(mutex_);
        changed_.wait(lock, [&] { return batches_.size() < MaxBatches || stopped_; });
        if (stopped_) return false;
        batches_.push_back(std::move(batch));
        changed_.notify_all();
        return true;
    }
    // The lexer's end: its error, if any, follows the requests read before it.
    void finish(std::exception_ptr error) {
        std::lock_guard lock(mutex_);
        error_ = error;
        finished_ = true;
        changed_.notify_all();
    }
    // The next batch, or false after the last (then the lexer's error is thrown).
    bool take(std::vector<Request> &batch) {
        std::unique_lock lock(mutex_);
        changed_.wait(lock, [&] { return !batches_.empty() || finished_; });
        if (batches_.empty()) {
            if (error_) std::rethrow_exception(error_);
            return false;
        }
        batch = std::move(batches_.front());
        batches_.pop_front();
        changed_.notify_all();
        return true;
    }
    void stop() {
        std::lock_guard lock(mutex_);
        stopped_ = true;
        changed_.notify_all();
    }
    // Handled batches go back to the lexer, which fills their requests again: each thread
    // frees only what it allocated (freeing the other's blocks contends for its heap). One that
    // held a large request is freed here instead of being kept.
    void giveBack(std::vector<Request> &&batch) {
        size_t values = 0;
        for (const Request &r : batch)
            for (const RibValue &v : r.args) values += v.size();
        if (values > 2 * BatchValues) return;
        std::lock_guard lock(mutex_);
        if (spare_.size() < MaxBatches) spare_.push_back(std::move(batch));
    }
    std::vector<Request> spare() {
        std::lock_guard lock(mutex_);
        if (spare_.empty()) return {};
        std::vector<Request> batch = std::move(spare_.front());
        spare_.pop_front();
        return batch;
    }

  private:
    std::mutex mutex_;
    std::condition_variable changed_;
    std::deque<std::vector<Request>> batches_, spare_;
    std::exception_ptr error_;
    bool finished_ = false, stopped_ = false;
};

}  // namespace

void RibParser::parse(Lexer &lexer) {
    RequestReader reader(lexer);
    Request req;
    while (reader.next(req)) handler_(req);
}

void RibParser::parsePipelined(Lexer &lexer) {
    RequestChannel channel;
    std::thread lexing([&] {
        std::exception_ptr error;
        std::vector<Request> batch;
        size_t used = 0;  // requests of `batch` filled; those after are spares to fill
        try {
            RequestReader reader(lexer);
            size_t values = 0;
            while (true) {
                if (used == batch.size()) batch.emplace_back();
                if (!reader.next(batch[used])) break;
                for (const RibValue &v : batch[used++].args) values += v.size();
                // A batch small enough to keep both threads busy, large enough to amortise
                // the hand-over.
                if (used >= RequestChannel::BatchRequests ||
                    values >= RequestChannel::BatchValues) {
                    batch.resize(used);
                    if (!channel.put(std::move(batch))) return;
                    batch = channel.spare();
                    used = values = 0;
                }
            }
        } catch (...) {
            error = std::current_exception();
        }
        batch.resize(used);
        // The requests before an error are handled before it is thrown, as without a pipeline.
        if (!batch.empty() && !channel.put(std::move(batch))) return;
        channel.finish(error);
    });
    try {
        std::vector<Request> batch;
        while (channel.take(batch)) {
            for (const Request &req : batch) handler_(req);
            channel.giveBack(std::move(batch));
        }
    } catch (...) {
        channel.stop();
        lexing.join();
        throw;
    }
    lexing.join();
}

}  // namespace penumbra
