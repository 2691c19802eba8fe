// UnnamedFile: a file without a name until it is finished, so that a killed render leaves none.
#include <catch2/catch.hpp>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "renderer/image/unnamedfile.h"
#include "scratch.h"

using namespace penumbra;
namespace fs = std::filesystem;

namespace {

std::string contents(const fs::path &path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

size_t entries(const fs::path &dir) {
    size_t n = 0;
    for ([[maybe_unused]] const auto &e : fs::directory_iterator(dir)) ++n;
    return n;
}

}  // namespace

TEST_CASE("an unnamed file shows in its folder only once named, and replaces what was there") {
    const test::Scratch scratch("unnamed");
    const fs::path target = scratch.dir / "frame.exr";
    std::ofstream(target, std::ios::binary) << "the old image";
    {
        UnnamedFile file(target.string());
        REQUIRE(file.valid());
        const std::string bytes(200000, 'x');  // more than one copy buffer, should it copy
        REQUIRE(::write(file.fd(), bytes.data(), bytes.size()) == ssize_t(bytes.size()));
        CHECK(entries(scratch.dir) == 1);  // only the old image
        CHECK(contents(target) == "the old image");
        CHECK(file.nameAs(target.string()).empty());
        CHECK(contents(target) == bytes);
    }
    CHECK(entries(scratch.dir) == 1);  // no temporary file beside it
    {
        // Closed without a name: nothing is left.
        UnnamedFile file((scratch.dir / "never.exr").string());
        REQUIRE(file.valid());
        REQUIRE(::write(file.fd(), "abc", 3) == 3);
    }
    CHECK(entries(scratch.dir) == 1);
    // A folder that is not there makes no file.
    CHECK(!UnnamedFile((scratch.dir / "missing" / "x.exr").string()).valid());
}
