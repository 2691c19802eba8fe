// The progress bar's line: what a frame's buckets have done, fitted to the terminal's width.
#pragma once

#include <string>

namespace penumbra {

struct ProgressState {
    int frame = 1;                 // the frame's place in the sequence
    long long frames = -1;         // the sequence's length (-1: not known)
    int done = 0, total = 0;       // buckets
    double elapsed = 0, left = 0;  // seconds, this frame
    double sequenceLeft = -1;      // seconds, the frames after this one too (-1: none follow)
};

// One line of at most columns - 1 characters (so that the cursor never wraps): the frame, a
// bar, the bucket counts, elapsed and remaining time. What does not fit is left out, least
// needed first: the sequence's time left, the elapsed time and the time left as the bar
// shrinks, then the bar itself.
std::string progressLine(const ProgressState &s, int columns);

}  // namespace penumbra
