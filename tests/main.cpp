#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>

#include <cstdlib>

#include <tbb/global_control.h>

#if defined(__SANITIZE_ADDRESS__)
// As in penumbra's main: LeakSanitizer can take a newer glibc's dynamic TLS block for 2.19's
// (google/sanitizers#1322) and die scanning it after the image plugin is loaded, so dynamic TLS
// is not tracked (the static TLS still is).
extern "C" const char *__asan_default_options() {
    return "intercept_tls_get_addr=0:suppressions=" PENUMBRA_SOURCE_DIR "/tools/asan.supp";
}
#endif

int main(int argc, char **argv) {
    // As in penumbra's main: the image library plugin's dependencies start no OpenBLAS pool, and
    // TBB's workers are joined before exit, so no thread is ending while LeakSanitizer runs.
    setenv("OPENBLAS_NUM_THREADS", "1", 0);
    tbb::task_scheduler_handle workers{tbb::attach{}};
    int failed = Catch::Session().run(argc, argv);
    tbb::finalize(workers, std::nothrow);
    return failed;
}
