#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>

#include <cstdlib>

#include <tbb/global_control.h>

#include "renderer/cli/sanitizerhooks.h"

int main(int argc, char **argv) {
    // As in penumbra's main: the image library plugin's dependencies start no OpenBLAS pool, and
    // TBB's workers are joined before exit, so no thread is ending while LeakSanitizer runs.
    setenv("OPENBLAS_NUM_THREADS", "1", 0);
    tbb::task_scheduler_handle workers{tbb::attach{}};
    int failed = Catch::Session().run(argc, argv);
    tbb::finalize(workers, std::nothrow);
    return failed;
}
