// The REYES visibility method: occlusion culling skips what is hidden before it is diced, and
// changes nothing that is seen.
#include <catch2/catch.hpp>

#include "renderer/dicing/piece.h"
#include "tests/helpers.h"

using namespace penumbra;
using namespace penumbra::test;

namespace {

const char *header = "Format 96 64 1\nPixelSamples 3 3\nProjection \"perspective\" \"fov\" [40]\n";
const char *wall =
    "AttributeBegin\nColor [0.2 0.5 0.8]\nSurface \"plastic\"\n"
    "Polygon \"P\" [-9 -9 4  9 -9 4  9 9 4  -9 9 4]\nAttributeEnd\n";
const char *spheres =
    "AttributeBegin\nTranslate -1 0 8\nSphere 1 -1 1 360\nTranslate 2 0 0\n"
    "Sphere 1 -1 1 360\nAttributeEnd\n";

std::string scene(const std::string &world) {
    return std::string(header) +
           "WorldBegin\nLightSource \"distantlight\" 1 \"from\" [0 1 -1] \"to\" [0 0 0]\n" + world +
           "WorldEnd\n";
}

}  // namespace

TEST_CASE("occlusion culling: what a wall hides is never diced, and the image is the wall's") {
    FrameResult wallOnly = renderRib(scene(wall)),
                hidden = renderRib(scene(std::string(wall) + spheres)),
                shown = renderRib(scene(spheres));
    REQUIRE(shown.stats.micropolygons > 0);
    CHECK(hidden.stats.piecesCulled > 0);
    // The spheres behind the wall add no micropolygon, and not one pixel changes.
    CHECK(hidden.stats.micropolygons == wallOnly.stats.micropolygons);
    bool same = true;
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 96; ++x)
            for (int k = 0; k < 5; ++k)
                same = same && hidden.film->pixel(x, y)[k] == wallOnly.film->pixel(x, y)[k];
    CHECK(same);
}

TEST_CASE("occlusion culling keeps what shows through a transparent wall and past its edge") {
    // Half-transparent: the spheres show through, so nothing may be culled behind it.
    std::string glass =
        "AttributeBegin\nOpacity [0.5 0.5 0.5]\nSurface \"constant\"\n"
        "Polygon \"P\" [-9 -9 4  9 -9 4  9 9 4  -9 9 4]\nAttributeEnd\n";
    FrameResult through = renderRib(scene(glass + spheres)), alone = renderRib(scene(glass));
    CHECK(through.stats.micropolygons > alone.stats.micropolygons);
    // A narrow opaque wall in front of one sphere: the other is diced and shaded in full.
    std::string narrow = "Polygon \"P\" [-3 -3 4  0 -3 4  0 3 4  -3 3 4]\n";
    FrameResult part = renderRib(scene(narrow + spheres)), spheresOnly = renderRib(scene(spheres));
    CHECK(part.stats.piecesCulled > 0);
    int differ = 0;
    for (int y = 0; y < 64; ++y)
        for (int x = 50; x < 96; ++x)  // the right sphere's side, past the filter's reach
            differ += part.film->pixel(x, y)[0] != spheresOnly.film->pixel(x, y)[0];
    CHECK(differ == 0);
}

TEST_CASE("pieces live while the buckets that need them are in flight, not for the whole frame") {
    // One patch over the whole view, rendered 128 pixels wide and 128 or 1024 tall: over six
    // times the pieces, but about as many at once (a few bucket rows' worth).
    auto frame = [](int height) {
        float h = height / 128.0f;
        std::string rib = "Format 128 " + std::to_string(height) + " 1\n";
        rib += "PixelSamples 2 2\nShadingRate 0.5\nProjection \"orthographic\"\n";
        rib += "ScreenWindow -1 1 " + std::to_string(-h) + " " + std::to_string(h) + "\n";
        rib += "Translate 0 0 5\nWorldBegin\nSurface \"constant\"\nPatch \"bilinear\" \"P\" [";
        for (float y : {-h - 1, h + 1})
            for (float x : {-2.0f, 2.0f})
                rib += std::to_string(x) + " " + std::to_string(y) + " 0 ";
        return renderRib(rib + "]\nWorldEnd\n", 1);
    };
    FrameResult low = frame(128), tall = frame(1024);
    REQUIRE(low.stats.grids > 50);
    CHECK(tall.stats.grids > 6 * low.stats.grids);
    CHECK(tall.stats.piecesClipped == 0);
    // Splitting the whole frame first would hold every piece at once, and grow as the grids do.
    // What grows here is the primitive's coarse pieces and bucket lists, a sixteenth as many.
    CHECK(tall.stats.memory.pieces * 2 < tall.stats.grids * sizeof(Piece));
    CHECK(tall.stats.memory.pieces < 4 * low.stats.memory.pieces);
}
