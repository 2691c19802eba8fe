// A scratch directory for files a test makes, removed when the test is done with it.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <string>
#include <system_error>

namespace penumbra::test {

// Named by the process too, so that test cases run side by side by ctest never share one.
struct Scratch {
    std::filesystem::path dir;
    explicit Scratch(const std::string &name)
        : dir(std::filesystem::temp_directory_path() /
              ("penumbra-test-" + name + "-" + std::to_string(::getpid()))) {
        std::filesystem::create_directories(dir);
    }
    ~Scratch() {
        std::error_code ec;
        std::filesystem::remove_all(dir, ec);
    }
    Scratch(const Scratch &) = delete;
    Scratch &operator=(const Scratch &) = delete;
    std::string path(const std::string &name) const { return (dir / name).string(); }
};

}  // namespace penumbra::test
