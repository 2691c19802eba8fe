#include "renderer/ri/framelist.h"

#include <cerrno>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

namespace penumbra {

namespace {

// A whole number filling all of `s` (a sign allowed), within int range.
long long number(const std::string &s, const std::string &whole) {
    if (s.empty()) throw std::invalid_argument("\"" + whole + "\": a frame number is missing");
    char *end = nullptr;
    errno = 0;
    long long v = std::strtoll(s.c_str(), &end, 10);
    if (*end != '\0' || errno == ERANGE || v < -1000000000LL || v > 1000000000LL)
        throw std::invalid_argument("\"" + whole + "\": \"" + s + "\" is not a frame number");
    return v;
}

}  // namespace

FrameList FrameList::parse(const std::string &text) {
    FrameList list;
    std::stringstream items(text);
    std::string item;
    while (std::getline(items, item, ',')) {
        Range r{0, 0, 1};
        // A range is FIRST-LAST (FIRST may be negative, so the dash is searched after it).
        size_t dash = item.find('-', 1);
        size_t x = item.find('x');
        if (dash == std::string::npos) {
            if (x != std::string::npos)
                throw std::invalid_argument("\"" + item + "\": a step needs a range (1-100x5)");
            r.first = r.last = number(item, item);
        } else {
            r.first = number(item.substr(0, dash), item);
            std::string rest = item.substr(dash + 1);
            size_t sx = rest.find('x');
            r.last = number(rest.substr(0, sx), item);
            if (sx != std::string::npos) r.step = number(rest.substr(sx + 1), item);
            if (r.last < r.first)
                throw std::invalid_argument("\"" + item + "\": the range runs backwards");
            if (r.step < 1)
                throw std::invalid_argument("\"" + item + "\": the step must be 1 or more");
        }
        list.ranges_.push_back(r);
    }
    if (list.ranges_.empty() || text.empty() || text.back() == ',')
        throw std::invalid_argument("\"" + text + "\": no frames");
    return list;
}

bool FrameList::contains(int frame) const {
    for (const Range &r : ranges_)
        if (inRange(r, frame)) return true;
    return false;
}

long long FrameList::count() const {
    long long n = 0;
    forEach([&](int) { return ++n <= MaxCounted; });
    return n > MaxCounted ? -1 : n;
}

}  // namespace penumbra
