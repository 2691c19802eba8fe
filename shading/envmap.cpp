#include "shading/envmap.h"

#include <filesystem>

#include <glm/gtc/matrix_transform.hpp>

#include "renderer/image/imagefile.h"

namespace penumbra {

Mat4 cubeFaceCameraFromWorld(int face) {
    const double q = glm::radians(90.0);
    switch (face) {
        case 0:
            return glm::rotate(Mat4(1.0), -q, glm::dvec3(0, 1, 0));  // +x
        case 1:
            return glm::rotate(Mat4(1.0), q, glm::dvec3(0, 1, 0));  // -x
        case 2:
            return glm::rotate(Mat4(1.0), q, glm::dvec3(1, 0, 0));  // +y
        case 3:
            return glm::rotate(Mat4(1.0), -q, glm::dvec3(1, 0, 0));  // -y
        case 4:
            return Mat4(1.0);  // +z
        default:
            return glm::rotate(Mat4(1.0), 2 * q, glm::dvec3(0, 1, 0));  // -z
    }
}

Vec3 latlongDirection(float s, float t) {
    // Inverse of OIIO's vector_to_latlong with y up: s = atan2(-x, z)/2pi + 1/2,
    // t = 1/2 - atan2(y, hypot(x, z))/pi.
    float phi = (s - 0.5f) * 2 * Pi, theta = (0.5f - t) * Pi;
    return Vec3(-std::cos(theta) * std::sin(phi), std::sin(theta), std::cos(theta) * std::cos(phi));
}

namespace {

bool latlongFromFaces(const Image images[6], int size, int channels, const std::string &out,
                      float fov, Diagnostics &diagnostics, const SourceLocation &where,
                      DistanceMap *distance);

}  // namespace

bool makeCubeFaceEnvironment(const std::string faces[6], const std::string &out, float fov,
                             Diagnostics &diagnostics, const SourceLocation &where) {
    Image images[6];
    int size = 0, channels = 3;
    for (int k = 0; k < 6; ++k) {
        std::error_code ec;
        if (!std::filesystem::is_regular_file(faces[k], ec)) {
            diagnostics.warning(
                where, "MakeCubeFaceEnvironment: \"" + faces[k] + "\" is not a regular file");
            return false;
        }
        // Colour multiplied by alpha, as an image in memory is.
        ReadOptions associated;
        associated.unassociated = false;
        std::string error = readImageFile(faces[k], images[k], associated);
        if (!error.empty() || images[k].channelCount() < 1) {
            diagnostics.warning(where, "MakeCubeFaceEnvironment: cannot read \"" + faces[k] +
                                           "\": " + (error.empty() ? "no channels" : error));
            return false;
        }
        size = std::max(size, images[k].width);
        channels = std::min(std::max(channels, images[k].channelCount()), 4);
    }
    return latlongFromFaces(images, size, channels, out, fov, diagnostics, where, nullptr);
}

bool makeCubeFaceEnvironment(const std::vector<std::vector<float>> &faces, int size, int channels,
                             const std::string &out, float fov, Diagnostics &diagnostics,
                             const SourceLocation &where, DistanceMap *distance) {
    Image images[6];
    for (int k = 0; k < 6; ++k) {
        images[k].width = images[k].height = size;
        images[k].channels.assign(size_t(channels), "");
        images[k].types.assign(size_t(channels), PixelType::Float);
        images[k].pixels = faces[k];
    }
    return latlongFromFaces(images, size, channels, out, fov, diagnostics, where, distance);
}

float DistanceMap::at(const Vec3 &d) const {
    // OIIO's lat-long convention, as latlongDirection inverts it.
    float s = std::atan2(-d.x, d.z) / (2 * Pi) + 0.5f;
    float t = 0.5f - std::atan2(d.y, std::hypot(d.x, d.z)) / Pi;
    int x = std::clamp(int(s * width), 0, width - 1),
        y = std::clamp(int(t * height), 0, height - 1);
    return distance[size_t(y) * width + x];
}

namespace {

bool latlongFromFaces(const Image images[6], int size, int channels, const std::string &out,
                      float fov, Diagnostics &diagnostics, const SourceLocation &where,
                      DistanceMap *distance) {
    float tanHalf = std::tan(radians(fov) * 0.5f);
    Mat4 cam[6];
    for (int k = 0; k < 6; ++k) cam[k] = cubeFaceCameraFromWorld(k);
    int W = 4 * size, H = 2 * size;
    // The fourth channel of a reflection map leaves the image for the distance map.
    int kept = distance ? 3 : channels;
    Image latlong;
    latlong.width = W, latlong.height = H;
    latlong.channels = {"R", "G", "B", "A"};
    latlong.channels.resize(size_t(kept));
    if (kept == 1) latlong.channels = {"Y"};
    latlong.types.assign(size_t(kept), PixelType::Float);
    latlong.pixels.resize(size_t(W) * H * kept);
    if (distance) {
        distance->width = W, distance->height = H;
        distance->distance.resize(size_t(W) * H);
    }
    std::vector<float> pixel;
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            Vec3 d = latlongDirection((x + 0.5f) / W, (y + 0.5f) / H);
            // The face that looks most nearly along d; it holds d inside its field of view.
            int best = 0;
            float bestZ = -2;
            Vec3 dc(0.0f);
            for (int k = 0; k < 6; ++k) {
                Vec3 c = transformVector(cam[k], d);
                if (c.z > bestZ) bestZ = c.z, best = k, dc = c;
            }
            const Image &face = images[best];
            float sx = (dc.x / dc.z / tanHalf + 1) * 0.5f * face.width;
            float sy = (1 - dc.y / dc.z / tanHalf) * 0.5f * face.height;
            pixel.assign(size_t(std::max(face.channelCount(), channels)), 0.0f);
            interpolateClamped(face, sx, sy, pixel.data());
            size_t at = size_t(y) * W + x;
            for (int c = 0; c < kept; ++c) latlong.pixels[at * kept + c] = pixel[size_t(c)];
            if (distance) distance->distance[at] = pixel[3];
        }
    std::string tmp = out + ".latlong.tif";
    if (std::string error = writeImageFile(tmp, "tiff", latlong); !error.empty()) {
        diagnostics.warning(where,
                            "MakeCubeFaceEnvironment: cannot write \"" + tmp + "\": " + error);
        return false;
    }
    std::string error = makeTextureFile(TextureKind::LatLong, tmp, out, "");
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    if (!error.empty())
        diagnostics.warning(where,
                            "MakeCubeFaceEnvironment: cannot make \"" + out + "\": " + error);
    return error.empty();
}

}  // namespace

}  // namespace penumbra
