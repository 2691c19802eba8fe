#include "renderer/render/progress.h"

#include <algorithm>
#include <cstdio>

namespace penumbra {

namespace {

std::string format(const char *fmt, double a, double b = 0) {
    char buf[96];
    std::snprintf(buf, sizeof buf, fmt, a, b);
    return buf;
}

}  // namespace

std::string progressLine(const ProgressState &s, int columns) {
    const int limit = std::max(0, columns - 1);
    const std::string frame = s.frames > 0 ? format("frame %.0f/%.0f", s.frame, double(s.frames))
                                           : format("frame %.0f", s.frame);
    const std::string counts = format("%.0f/%.0f buckets", s.done, s.total);
    const std::string elapsed = format("%.1fs elapsed", s.elapsed);
    const std::string left = format("%.1fs left", s.left);
    const std::string sequence =
        s.sequenceLeft >= 0 ? format(", sequence %.0fs left", s.sequenceLeft) : "";
    auto bar = [&](int width) {
        if (width <= 0) return std::string();
        int filled =
            s.total > 0 ? int(double(width) * std::clamp(s.done, 0, s.total) / s.total) : 0;
        return " [" + std::string(size_t(filled), '#') + std::string(size_t(width - filled), ' ') +
               "]";
    };
    // Longest first; the first that fits is the line. The bar outlasts the elapsed time.
    const std::string tails[] = {"  " + elapsed + "  " + left + sequence,
                                 "  " + elapsed + "  " + left, "  " + left, ""};
    for (const std::string &tail : tails)
        for (int width : {30, 20, 10}) {
            std::string line = frame + bar(width) + " " + counts + tail;
            if (int(line.size()) <= limit) return line;
        }
    for (const std::string &tail : tails) {
        std::string line = frame + " " + counts + tail;
        if (int(line.size()) <= limit) return line;
    }
    return (frame + " " + counts).substr(0, size_t(limit));
}

}  // namespace penumbra
