#include "renderer/sampling/adaptive.h"

#include <algorithm>
#include <cmath>

namespace penumbra {

namespace {
// A pixel stops at this fraction of the target: its estimate reads low and swings low by chance
// (measured on the defocused edge, stopping at the target itself left 1.3 times its error).
constexpr float StopFraction = 0.25f;
}  // namespace

int AdaptiveSettings::maxBatches(int perPixel) const {
    if (!enabled()) return 1;
    int most = maxSamples > 0 ? maxSamples : 16 * perPixel;
    return std::max(1, (most + perPixel - 1) / perPixel);
}

BucketSampler::BucketSampler(const SampleSettings &sampling, const AdaptiveSettings &adaptive,
                             const PixelRect &rect)
    : sampling_(sampling),
      adaptive_(adaptive),
      rect_(rect),
      perPixel_(sampling.perPixel()),
      maxBatches_(adaptive.maxBatches(sampling.perPixel())) {
    size_t pixels = size_t(std::max(rect.width(), 0)) * size_t(std::max(rect.height(), 0));
    batches_.assign(pixels, 0);
    estimate_.assign(pixels, 0.0f);
    sampleSum_.assign(4 * pixels, 0.0), sampleSquares_.assign(4 * pixels, 0.0);
    batchMeans_.assign(4 * pixels * size_t(maxBatches_), 0.0f);
    meanVariance_.assign(pixels, 0.0f);
    varying_.assign(pixels, 0);
    done_.assign(pixels, 0);
}

const SampleSet *BucketSampler::next() {
    if (batch_ > 0 && (!adaptive_.enabled() || batch_ >= maxBatches_ ||
                       std::all_of(done_.begin(), done_.end(), [](uint8_t d) { return d; }))) {
        if (!sets_.empty()) merge();
        return nullptr;
    }
    SampleSettings s = sampling_;
    s.batch = batch_;
    generateSamples(s, rect_, current_);
    if (batch_ > 0) {
        current_.active.resize(done_.size());
        for (size_t p = 0; p < done_.size(); ++p) current_.active[p] = !done_[p];
    }
    ++batch_;
    return &current_;
}

void BucketSampler::add(SampleResults &&results) {
    for (size_t p = 0; p < batches_.size(); ++p)
        if (current_.isActive(p)) ++batches_[p];
    if (adaptive_.enabled() || adaptive_.estimateUniform) estimate(current_, results);
    sets_.push_back(std::move(current_));
    results_.push_back(std::move(results));
    current_ = SampleSet{};
}

void BucketSampler::estimate(const SampleSet &set, const SampleResults &r) {
    const int N = perPixel_, W = rect_.width(), H = rect_.height();
    const float target = adaptive_.variance;
    // Each pixel's sums over its samples, and this batch's mean.
    for (size_t p = 0; p < batches_.size(); ++p) {
        if (!set.isActive(p)) continue;
        int B = batches_[p];
        float *means = &batchMeans_[(p * maxBatches_ + size_t(B - 1)) * 4];
        for (int c = 0; c < 4; ++c) {
            double sum = 0, squares = 0;
            for (size_t s = p * N; s < (p + 1) * N; ++s) {
                double v = c < 3 ? r.color[3 * s + c] : r.alpha[s];
                sum += v, squares += v * v;
            }
            sampleSum_[4 * p + c] += sum;
            sampleSquares_[4 * p + c] += squares;
            means[c] = float(sum / N);
        }
        // The variance of the mean as if the samples were independent: stratified samples do
        // better, so this bound is safe to stop on. It is the estimate after one batch.
        double n = double(B) * N, iid = 0, halves = 0;
        for (int c = 0; c < 4; ++c) {
            double sum = sampleSum_[4 * p + c], sq = sampleSquares_[4 * p + c];
            if (n > 1) iid = std::max(iid, std::max(0.0, sq - sum * sum / n) / (n - 1) / n);
        }
        if (B > 1) {
            // The first half of the batches against the second: each half is a stratified set
            // of its own (a net, for Sobol), and the whole is better than either. The mean of
            // two independent halves has a quarter of their difference's square as variance;
            // the halves of one sequence agree better than that, so the estimate errs high.
            // (The spread of single batch means would err high by the square root of B.)
            int h = B / 2;
            const float *m = &batchMeans_[p * maxBatches_ * 4];
            for (int c = 0; c < 4; ++c) {
                double a = 0, b = 0;
                for (int k = 0; k < h; ++k) a += m[4 * k + c];
                for (int k = h; k < B; ++k) b += m[4 * k + c];
                double d = a / h - b / (B - h);
                // Unequal halves (B odd): the variance of h and B-h batch means, scaled to B.
                halves = std::max(halves, d * d * (double(h) * (B - h)) / (double(B) * B));
            }
        }
        // One sample alone says nothing of its spread: such a pixel varies until it has two.
        varying_[p] = n < 2 || iid > target;
        meanVariance_[p] = float(halves);
        estimate_[p] = float(iid);
    }
    if (!adaptive_.enabled()) return;
    // Decisions, once every pixel of the batch has its estimate (they read their neighbours').
    auto neighbours = [&](size_t p, auto &&visit) {
        int x = int(p % size_t(W)), y = int(p / size_t(W));
        for (int j = std::max(0, y - 1); j <= std::min(H - 1, y + 1); ++j)
            for (int i = std::max(0, x - 1); i <= std::min(W - 1, x + 1); ++i)
                if (i != x || j != y) visit(size_t(j) * W + i);
    };
    std::vector<uint8_t> done = done_;
    for (size_t p = 0; p < batches_.size(); ++p) {
        if (!set.isActive(p)) continue;
        int B = batches_[p];
        if (B >= maxBatches_) {
            done[p] = 1;
        } else if (!varying_[p]) {
            // Samples that all agree may have missed a thin feature: with n of them, it likely
            // covers less than 3/n of the pixel (the rule of three). So while a neighbour
            // differs by more than n/3 times the standard error allowed, the pixel takes more.
            auto mean = [&](size_t q, int c) {
                return sampleSum_[4 * q + c] / (double(batches_[q]) * N);
            };
            double contrast = 0;
            neighbours(p, [&](size_t q) {
                if (!varying_[q]) return;
                for (int c = 0; c < 4; ++c)
                    contrast = std::max(contrast, std::abs(mean(q, c) - mean(p, c)));
            });
            done[p] = 3 * contrast <= double(B) * N * std::sqrt(StopFraction * target);
        }
        if (done[p] || !varying_[p] || B < 2) {
            if (varying_[p] && B >= 2) estimate_[p] = meanVariance_[p];
            continue;
        }
        // One difference of halves is a rough estimate: pooled with the varying neighbours'
        // (a blurred band varies smoothly), two halves agreeing by chance do not stop a pixel.
        double pooled = meanVariance_[p];
        int count = 1;
        neighbours(p, [&](size_t q) {
            if (batches_[q] < 2 || !varying_[q]) return;
            // A neighbour with other batches: its estimate scaled to this pixel's count.
            pooled += double(meanVariance_[q]) * batches_[q] / B;
            ++count;
        });
        float var = float(pooled / count);
        estimate_[p] = var;
        done[p] = var <= StopFraction * target;
    }
    done_ = std::move(done);
}

void BucketSampler::merge() {
    if (sets_.size() == 1) {
        merged_ = std::move(sets_[0]);
        mergedResults_ = std::move(results_[0]);
    } else {
        const int N = perPixel_, A = results_[0].channels;
        merged_.rect = rect_;
        merged_.perPixel = N;
        mergedResults_.channels = A;
        for (size_t b = 0; b < sets_.size(); ++b) {
            const SampleSet &S = sets_[b];
            const SampleResults &R = results_[b];
            for (size_t p = 0; p < batches_.size(); ++p) {
                if (!S.isActive(p)) continue;
                float w = 1.0f / float(batches_[p]);  // the inverse of the pixel's density
                for (size_t s = p * N; s < (p + 1) * N; ++s) {
                    merged_.x.push_back(S.x[s]);
                    merged_.y.push_back(S.y[s]);
                    weights_.push_back(w);
                    mergedResults_.color.insert(mergedResults_.color.end(), &R.color[3 * s],
                                                &R.color[3 * s] + 3);
                    mergedResults_.alpha.push_back(R.alpha[s]);
                    mergedResults_.depth.push_back(R.depth[s]);
                    mergedResults_.values.insert(mergedResults_.values.end(),
                                                 R.values.begin() + s * A,
                                                 R.values.begin() + (s + 1) * A);
                }
            }
        }
    }
    sets_.clear();
    results_.clear();
}

size_t BucketSampler::bytes() const {
    size_t n = current_.bytes() + merged_.bytes() + mergedResults_.bytes() + heapBytes(weights_);
    for (const SampleSet &s : sets_) n += s.bytes();
    for (const SampleResults &r : results_) n += r.bytes();
    return n + heapBytes(batches_) + heapBytes(sampleSum_) + heapBytes(sampleSquares_) +
           heapBytes(batchMeans_) + heapBytes(meanVariance_) + heapBytes(estimate_) +
           heapBytes(varying_) + heapBytes(done_);
}

}  // namespace penumbra
