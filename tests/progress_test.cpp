// The progress bar's line: it fits every terminal width without wrapping, keeps the counts
// while anything fits, and leaves out the least needed parts first.
#include <catch2/catch.hpp>

#include "renderer/render/progress.h"

using namespace penumbra;

TEST_CASE("the progress line fits the terminal's width and keeps the counts", "[progress]") {
    ProgressState s;
    s.frame = 12, s.frames = 240;
    s.done = 37, s.total = 120;
    s.elapsed = 12.5, s.left = 28.1, s.sequenceLeft = 9123;
    for (int columns = 0; columns <= 200; ++columns) {
        INFO("columns " << columns);
        std::string line = progressLine(s, columns);
        CHECK(int(line.size()) <= std::max(0, columns - 1));  // the cursor never wraps
        if (columns >= 30) CHECK_THAT(line, Catch::Contains("37/120 buckets"));
    }
    std::string wide = progressLine(s, 200);
    CHECK_THAT(wide, Catch::StartsWith("frame 12/240 [#########"));
    CHECK_THAT(wide, Catch::Contains("12.5s elapsed") && Catch::Contains("sequence 9123s left"));
    std::string narrow = progressLine(s, 60);
    CHECK_THAT(narrow, Catch::Contains("28.1s left"));
    CHECK_THAT(narrow, !Catch::Contains("sequence"));  // the least needed part goes first
    std::string tiny = progressLine(s, 40);
    CHECK_THAT(tiny, !Catch::Contains("["));  // then the bar
}

TEST_CASE("the progress bar fills with the buckets done", "[progress]") {
    ProgressState s;
    s.total = 10;
    for (int done : {0, 5, 10}) {
        s.done = done;
        std::string line = progressLine(s, 120);
        size_t open = line.find('['), close = line.find(']');
        REQUIRE(open != std::string::npos);
        std::string bar = line.substr(open + 1, close - open - 1);
        CHECK(bar.size() == 30);
        CHECK(std::count(bar.begin(), bar.end(), '#') == 3 * done);
    }
    s.done = 3, s.total = 0;  // no buckets: an empty bar, no division by zero
    CHECK_THAT(progressLine(s, 120), Catch::Contains("3/0 buckets"));
}
