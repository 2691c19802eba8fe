// FrameStream: a sequence's files read ahead of the renderer through a bounded queue.
#include <catch2/catch.hpp>

#include <chrono>
#include <fstream>
#include <thread>

#include "helpers.h"
#include "renderer/ri/framestream.h"

using namespace penumbra;

namespace {

std::string frames(int first, int count, const std::string &body = "Sphere 1 -1 1 360\n") {
    std::string rib = "Format 16 16 1\n";
    for (int f = first; f < first + count; ++f)
        rib += "FrameBegin " + std::to_string(f) + "\nWorldBegin\n" + body + "WorldEnd\nFrameEnd\n";
    return rib;
}

std::vector<int> drain(FrameStream &stream, std::vector<std::shared_ptr<const Scene>> *scenes) {
    std::vector<int> numbers;
    while (std::optional<Job> job = stream.next())
        if (job->scene) {
            numbers.push_back(job->scene->frame);
            if (scenes) scenes->push_back(job->scene);
        }
    return numbers;
}

}  // namespace

TEST_CASE("a stream hands over the frames of several files in order, as one sequence") {
    test::Scratch dir("framestream");
    std::ofstream(dir.path("a.rib")) << frames(1, 3);
    std::ofstream(dir.path("b.rib")) << frames(4, 2);
    Diagnostics quiet;
    FrameStreamSettings s;
    s.files = {dir.path("a.rib"), dir.path("b.rib")};
    FrameStream all(s, quiet);
    std::vector<std::shared_ptr<const Scene>> scenes;
    CHECK(drain(all, &scenes) == std::vector<int>{1, 2, 3, 4, 5});
    // The same Sphere in every frame and file: built once, shared by all.
    for (auto &scene : scenes) {
        REQUIRE(scene->primitives.size() == 1);
        CHECK(scene->primitives[0].shapes[0] == scenes[0]->primitives[0].shapes[0]);
    }
    CHECK(scenes[0]->shapesReused == 0);
    CHECK(scenes[4]->shapesReused == 1);

    // --frames runs across the files: the list is the sequence's, not a file's.
    s.frames = FrameList::parse("2,4-5");
    FrameStream some(s, quiet);
    CHECK(drain(some, nullptr) == std::vector<int>{2, 4, 5});
    CHECK(some.framesSkipped() == 2);
    CHECK(some.framesFound() == std::vector<int>{1, 2, 3, 4, 5});
}

TEST_CASE("the reader stays at most its capacity of frames ahead of the renderer") {
    test::Scratch dir("framestream-bound");
    std::ofstream(dir.path("long.rib")) << frames(1, 200);
    Diagnostics quiet;
    FrameStreamSettings s;
    s.files = {dir.path("long.rib")};
    s.capacity = 2;
    FrameStream stream(s, quiet);
    for (int taken = 1; taken <= 5; ++taken) {
        std::optional<Job> job = stream.next();
        REQUIRE(job);
        // Time for the reader to run ahead as far as it may.
        std::this_thread::sleep_for(std::chrono::milliseconds(30));
        // The one taken, the queue's two, and none more.
        CHECK(stream.framesRead() <= taken + 2);
        CHECK(stream.framesRead() >= taken);
    }
    // Leaving with 195 frames unread stops the reader (the destructor must not hang).
}

TEST_CASE("a parse error comes after the frames before it, and with --validate-first before any") {
    test::Scratch dir("framestream-error");
    std::string rib = frames(1, 2) + "FrameBegin 3\nWorldBegin\nSphere 1 -1 1 nan\nWorldEnd\n";
    std::ofstream(dir.path("bad.rib")) << rib;
    Diagnostics quiet;
    FrameStreamSettings s;
    s.files = {dir.path("bad.rib")};
    {
        FrameStream stream(s, quiet);
        CHECK(stream.next()->scene->frame == 1);
        CHECK(stream.next()->scene->frame == 2);
        CHECK_THROWS_WITH(stream.next(), Catch::Contains("bad.rib:14"));
    }
    s.validateFirst = true;
    FrameStream validated(s, quiet);
    CHECK_THROWS_WITH(validated.next(), Catch::Contains("bad.rib:14"));
}

TEST_CASE("moreFrames looks one frame ahead without taking it") {
    Diagnostics quiet;
    test::Scratch dir("framestream-more");
    std::ofstream(dir.path("two.rib")) << frames(7, 2);
    FrameStreamSettings s;
    s.files = {dir.path("two.rib")};
    FrameStream stream(s, quiet);
    REQUIRE(stream.next()->scene->frame == 7);
    CHECK(stream.moreFrames());
    REQUIRE(stream.next()->scene->frame == 8);
    CHECK_FALSE(stream.moreFrames());
    CHECK_FALSE(stream.next());
}
