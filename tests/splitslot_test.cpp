// The REYES method's split slots: binned to the buckets of their span, and freed after the last
// of them.
#include <catch2/catch.hpp>

#include "renderer/reyes/splitslot.h"

using namespace penumbra;

namespace {

// A slot over buckets (0..2, 0..1) split into 100 children, child k binned to bucket k % 6.
struct Slot : SplitSlot<double, int> {
    Slot() {
        span = {0, 2, 0, 1};
        buckets = span.count();
        children.assign(100, 1.0);
        slots.reset(new int[100]);
        start.assign(7, 0);
        for (int k = 0; k < 100; ++k) ++start[size_t(k % 6 + 1)];
        for (size_t k = 1; k < start.size(); ++k) start[k] += start[k - 1];
        std::vector<int> fill(start.begin(), start.end() - 1);
        binned.resize(100);
        for (int k = 0; k < 100; ++k) binned[size_t(fill[size_t(k % 6)]++)] = k;
        bytes = heldBytes();
        split = true;
    }
};

}  // namespace

TEST_CASE("a split slot gives each bucket of its span its children, in order") {
    Slot slot;
    CHECK(slot.span.count() == 6);
    std::vector<int> got;
    slot.forEachIn(1, 1, [&](int k) { got.push_back(k); });  // bucket index 4
    REQUIRE(got.size() == 16);
    for (size_t q = 0; q < got.size(); ++q) CHECK(got[q] == 4 + 6 * int(q));
    CHECK((BucketSpan{0, 5, 0, 5}.within({3, 9, -2, 1}).count()) == 3 * 2);
    CHECK(BucketSpan{}.count() == 0);
}

TEST_CASE("a split slot frees what it split into after its last bucket, not before") {
    Slot slot;
    const uint64_t held = slot.heldBytes();
    CHECK(held >= 100 * (sizeof(double) + sizeof(int)) + 107 * sizeof(int));
    CHECK(slot.bytes == held);
    for (int b = 0; b < 5; ++b) {
        CHECK(slot.release() == 0);
        CHECK(slot.children.size() == 100);
    }
    CHECK(slot.release() == held);
    // The storage itself is gone, not just the elements: a frame's pieces would otherwise stay
    // until its end while the gauge said they were freed.
    CHECK(slot.children.capacity() == 0);
    CHECK(slot.start.capacity() == 0);
    CHECK(slot.binned.capacity() == 0);
    CHECK(!slot.slots);
    CHECK(slot.heldBytes() == 0);
    CHECK(slot.bytes == 0);
}
