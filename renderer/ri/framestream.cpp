#include "renderer/ri/framestream.h"

#include <utility>

namespace penumbra {

FrameStream::FrameStream(FrameStreamSettings settings, Diagnostics &diagnostics)
    : settings_(std::move(settings)), diagnostics_(diagnostics) {
    if (settings_.validateFirst)
        read();  // everything, here, before the first job is taken
    else
        reader_ = std::thread([this] { read(); });
}

FrameStream::~FrameStream() {
    {
        std::lock_guard lock(mutex_);
        cancelled_ = true;
    }
    changed_.notify_all();
    if (reader_.joinable()) reader_.join();
}

void FrameStream::push(Job job) {
    std::unique_lock lock(mutex_);
    bool frame = job.scene != nullptr;
    // Texture conversions are small; frames wait for room.
    if (frame && !settings_.validateFirst)
        changed_.wait(lock, [&] { return queuedFrames_ < settings_.capacity || cancelled_; });
    if (cancelled_) throw Cancelled{};
    queuedFrames_ += frame;
    framesRead_ += frame;
    queue_.push_back(std::move(job));
    changed_.notify_all();
}

void FrameStream::read() {
    std::exception_ptr error;
    std::vector<int> found;
    int skipped = 0;
    try {
        for (const std::string &file : settings_.files) {
            RiContext ri(diagnostics_, [&](Job job) { push(std::move(job)); });
            ri.selectFrames(settings_.frames);
            ri.shareShapes(&shapes_);
            ri.pipelineParse(settings_.pipelineParse);
            try {
                ri.parseFile(file);  // "-" streams standard input
                ri.finish({file == "-" ? "<stdin>" : file, 0});
            } catch (...) {
                found.insert(found.end(), ri.framesFound().begin(), ri.framesFound().end());
                throw;
            }
            found.insert(found.end(), ri.framesFound().begin(), ri.framesFound().end());
            skipped += ri.framesSkipped();
        }
    } catch (const Cancelled &) {
    } catch (...) {
        error = std::current_exception();
    }
    std::lock_guard lock(mutex_);
    error_ = error;
    found_ = std::move(found);
    skipped_ = skipped;
    done_ = true;
    changed_.notify_all();
}

std::optional<Job> FrameStream::next() {
    std::unique_lock lock(mutex_);
    changed_.wait(lock, [&] { return !queue_.empty() || done_; });
    if (settings_.validateFirst && error_) queue_.clear();  // bad input anywhere: nothing runs
    if (queue_.empty()) {
        if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
        return std::nullopt;
    }
    Job job = std::move(queue_.front());
    queue_.pop_front();
    queuedFrames_ -= job.scene != nullptr;
    changed_.notify_all();
    return job;
}

bool FrameStream::moreFrames() {
    std::unique_lock lock(mutex_);
    auto queuedFrame = [&] {
        for (const Job &j : queue_)
            if (j.scene) return true;
        return false;
    };
    changed_.wait(lock, [&] { return queuedFrame() || done_; });
    return queuedFrame();
}

}  // namespace penumbra
