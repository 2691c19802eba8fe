// A sequence's RIB files read on a thread of their own, their jobs handed over through a bounded
// queue: frame N renders while frame N+1 parses, and only a few frames are held at once, so
// memory follows the largest frame, not the length of the shot.
#pragma once

#include <condition_variable>
#include <deque>
#include <exception>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "renderer/ri/framelist.h"
#include "renderer/ri/ricontext.h"
#include "renderer/ri/shapecache.h"

namespace penumbra {

struct FrameStreamSettings {
    std::vector<std::string> files;   // read in order, one sequence; "-" is standard input
    std::optional<FrameList> frames;  // --frames
    size_t capacity = 1;              // frames parsed ahead of the one rendering
    // --validate-first: parse everything before handing on any job, so that bad input
    // anywhere renders nothing.
    bool validateFirst = false;
    // Large files lex on a thread of their own while their requests are handled: for frames
    // that may use more than one thread.
    bool pipelineParse = false;
};

class FrameStream {
  public:
    FrameStream(FrameStreamSettings settings, Diagnostics &diagnostics);
    ~FrameStream();  // stops the reader where it is
    FrameStream(const FrameStream &) = delete;
    FrameStream &operator=(const FrameStream &) = delete;

    // The next job in input order, or nothing after the last. The reader's error (a RibError
    // with its FILE:LINE) is thrown here once every job parsed before it has been taken.
    std::optional<Job> next();
    // Whether another frame follows the jobs taken so far (waits until the reader knows).
    bool moreFrames();

    // After the end: the FrameBegin numbers the input held, and how many --frames left out.
    const std::vector<int> &framesFound() const { return found_; }
    // Frames the reader has handed over so far: at most `capacity` ahead of those taken.
    int framesRead() {
        std::lock_guard lock(mutex_);
        return framesRead_;
    }
    int framesSkipped() const { return skipped_; }

  private:
    struct Cancelled {};
    void read();
    void push(Job job);

    FrameStreamSettings settings_;
    Diagnostics &diagnostics_;
    ShapeCache shapes_;  // shared by the files: a static set written into every file is reused
    std::mutex mutex_;
    std::condition_variable changed_;
    std::deque<Job> queue_;
    size_t queuedFrames_ = 0;
    int framesRead_ = 0;
    bool done_ = false, cancelled_ = false;
    std::exception_ptr error_;
    std::vector<int> found_;
    int skipped_ = 0;
    std::thread reader_;
};

}  // namespace penumbra
