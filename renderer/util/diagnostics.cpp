#include "renderer/util/diagnostics.h"

#include <cstdio>

namespace penumbra {

std::string formatNumber(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
}

void Diagnostics::emit(const SourceLocation &where, const std::string &message) {
    if (mode_ == WarningMode::Abort) throw RibError(where, message + " (ErrorHandler \"abort\")");
    ++count_;
    if (out_ && !quiet_ && mode_ == WarningMode::Print)
        *out_ << where.str() << ": warning: " << message << '\n' << std::flush;
}

void Diagnostics::warning(const SourceLocation &where, const std::string &message) {
    std::lock_guard lock(mutex_);
    emit(where, message);
}

void Diagnostics::error(const SourceLocation &where, const std::string &message) {
    std::lock_guard lock(mutex_);
    if (mode_ == WarningMode::Abort) throw RibError(where, message);
    ++errors_;
    if (out_) *out_ << where.str() << ": error: " << message << '\n' << std::flush;
}

void Diagnostics::warning(const std::string &message) {
    std::lock_guard lock(mutex_);
    emit({"penumbra", 0}, message);
}

void Diagnostics::warningOnce(const std::string &key, const SourceLocation &where,
                              const std::string &message) {
    std::lock_guard lock(mutex_);
    if (!seen_.insert(key).second) return;
    emit(where, message);
}

void Diagnostics::warningOnce(const std::string &key, const std::string &message) {
    std::lock_guard lock(mutex_);
    if (!seen_.insert(key).second) return;
    emit({"penumbra", 0}, message);
}

}  // namespace penumbra
