// Errors and warnings with FILE:LINE context, shared by the RIB boundary and the renderer.
#pragma once

#include <mutex>
#include <ostream>
#include <set>
#include <stdexcept>
#include <string>

namespace penumbra {

struct SourceLocation {
    std::string file;
    int line = 0;
    // Line 0 is the file (or the command line, "penumbra") as a whole.
    std::string str() const { return line > 0 ? file + ":" + std::to_string(line) : file; }
};

// A number as a message shows it: "73035", "1e+38", "0.5".
std::string formatNumber(double v);

// Thrown for bad user input; the CLI turns it into "FILE:LINE: error: ..." and exit status 1.
class RibError : public std::runtime_error {
  public:
    RibError(const SourceLocation &where, const std::string &message)
        : std::runtime_error(where.str() + ": error: " + message),
          where_(where),
          message_(message) {}
    const SourceLocation &where() const { return where_; }
    const std::string &message() const { return message_; }

  private:
    SourceLocation where_;
    std::string message_;
};

// What a warning does (RI ErrorHandler): nothing, print, or end the run as an error.
enum class WarningMode { Ignore, Print, Abort };

// Collects warnings; "once" warnings are printed for the first request of a kind only.
// Thread-safe because buckets warn from worker threads.
class Diagnostics {
  public:
    explicit Diagnostics(std::ostream *out = nullptr) : out_(out) {}
    void warning(const SourceLocation &where, const std::string &message);
    void warningOnce(const std::string &key, const SourceLocation &where,
                     const std::string &message);
    void warning(const std::string &message);
    // An error that does not stop the run (a shader that fails to compile): printed, counted,
    // and the run exits 1 at its end.
    void error(const SourceLocation &where, const std::string &message);
    int errorCount() const {
        std::lock_guard lock(mutex_);
        return errors_;
    }
    void warningOnce(const std::string &key, const std::string &message);
    int warningCount() const {
        std::lock_guard lock(mutex_);
        return count_;
    }
    void setQuiet(bool quiet) { quiet_ = quiet; }
    void setMode(WarningMode mode) {
        std::lock_guard lock(mutex_);
        mode_ = mode;
    }

  private:
    void emit(const SourceLocation &where, const std::string &message);
    std::ostream *out_;
    bool quiet_ = false;
    WarningMode mode_ = WarningMode::Print;
    mutable std::mutex mutex_;
    std::set<std::string> seen_;
    int count_ = 0;
    int errors_ = 0;
};

}  // namespace penumbra
