// --frames: the frame lists a user gives, and frames outside them skipped while parsing.
#include <catch2/catch.hpp>

#include <stdexcept>

#include "helpers.h"
#include "renderer/ri/framelist.h"

using namespace penumbra;

TEST_CASE("frame lists: single frames, ranges, steps and comma lists") {
    FrameList one = FrameList::parse("12");
    CHECK(one.contains(12));
    CHECK(!one.contains(11));
    FrameList range = FrameList::parse("10-20");
    CHECK(range.contains(10));
    CHECK(range.contains(20));
    CHECK(!range.contains(21));
    FrameList step = FrameList::parse("1-100x5");
    CHECK(step.contains(1));
    CHECK(step.contains(96));
    CHECK(!step.contains(2));
    CHECK(!step.contains(100));
    FrameList list = FrameList::parse("3,7-9,-2");
    for (int f : {3, 7, 8, 9, -2}) CHECK(list.contains(f));
    for (int f : {4, 6, 10, -1}) CHECK(!list.contains(f));
    for (const char *bad :
         {"", "a", "1-", "-", "5-1", "1-10x0", "3x2", "1,,2", "1,", "99999999999"}) {
        INFO(bad);
        CHECK_THROWS_AS(FrameList::parse(bad), std::invalid_argument);
    }
}

TEST_CASE("frames outside the list are parsed but not built or handed on") {
    // Frame 2's polygon is malformed: built, it would be an error; skipped, it is not looked at.
    const std::string rib =
        "FrameBegin 1\nWorldBegin\nSphere 1 -1 1 360\nWorldEnd\nFrameEnd\n"
        "FrameBegin 2\nWorldBegin\nPolygon \"P\" [0 0 0 1 0 0 0 1 0] "
        "\"Cs\" [1 0 0]\nMotionBegin [0 1]\nSphere 1 -1 1 360\n"
        "Sphere 2 -2 2 360\nMotionEnd\nWorldEnd\nFrameEnd\n"
        "FrameBegin 3\nWorldBegin\nSphere 1 -1 1 360\nCone 1 1 360\nWorldEnd\n"
        "FrameEnd\n";
    auto parse = [&](const std::string &list) {
        Diagnostics quiet;
        std::vector<std::shared_ptr<const Scene>> scenes;
        RiContext ri(quiet, [&](Job job) {
            if (job.scene) scenes.push_back(job.scene);
        });
        ri.selectFrames(FrameList::parse(list));
        ri.parseText(rib, "test.rib");
        ri.finish({"test.rib", 0});
        return std::make_pair(scenes, ri.framesSkipped());
    };
    auto [odd, skipped] = parse("1,3");
    REQUIRE(odd.size() == 2);
    CHECK(odd[0]->frame == 1);
    CHECK(odd[1]->frame == 3);
    CHECK(odd[1]->primitives.size() == 2);
    CHECK(skipped == 1);
    // Selecting frame 2 builds it, and its error is found.
    CHECK_THROWS_AS(parse("2"), RibError);
    // Block errors are still found in skipped frames.
    Diagnostics quiet;
    RiContext ri(quiet, nullptr);
    ri.selectFrames(FrameList::parse("9"));
    CHECK_THROWS_AS(ri.parseText("FrameBegin 1\nWorldBegin\nAttributeEnd\n", "test.rib"), RibError);
}
