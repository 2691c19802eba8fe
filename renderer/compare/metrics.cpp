#include "renderer/compare/metrics.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "renderer/compare/flip.h"
#include "renderer/image/imagefile.h"

namespace penumbra {

bool readCompareImage(const std::string &path, CompareImage *image, std::string *error) {
    std::error_code ec;
    if (!std::filesystem::exists(path, ec)) {
        *error = "no such file";
        return false;
    }
    if (!std::filesystem::is_regular_file(path, ec)) {
        *error = "not a regular file";
        return false;
    }
    // The values the file stores: no association with alpha, no colour conversion.
    Image file;
    if (std::string e = readImageFile(path, file); !e.empty()) {
        *error = e;
        return false;
    }
    int nch = file.channelCount();
    image->path = path;
    image->width = file.width;
    image->height = file.height;
    image->channels = nch;
    image->eightBit = !file.types.empty() && file.types[0] == PixelType::UInt8;
    if (nch < 1 || file.width < 1 || file.height < 1) {
        *error = "has no pixels";
        return false;
    }
    size_t n = size_t(file.width) * file.height;
    image->rgb.resize(3 * n);
    for (size_t i = 0; i < n; ++i)
        for (int c = 0; c < 3; ++c)
            image->rgb[3 * i + c] = file.pixels[i * nch + (nch >= 3 ? c : 0)];
    return true;
}

const std::vector<std::string> &compareMetricNames() {
    static const std::vector<std::string> names = {"rmse",    "psnr", "relmse", "mae",
                                                   "max_abs", "ssim", "flip"};
    return names;
}

double metricValue(const CompareMetrics &m, const std::string &name) {
    if (name == "rmse") return m.rmse;
    if (name == "psnr") return m.psnr;
    if (name == "relmse") return m.relmse;
    if (name == "mae") return m.mae;
    if (name == "max_abs") return m.maxAbs;
    if (name == "ssim") return m.ssim;
    return m.flip;
}

double ssim(const CompareImage &a, const CompareImage &b) {
    const int w = a.width, h = a.height, r = 5;
    const double sigma = 1.5, C1 = 0.01 * 0.01, C2 = 0.03 * 0.03;
    double k[2 * r + 1], ks = 0;
    for (int i = -r; i <= r; ++i) ks += k[i + r] = std::exp(-i * i / (2 * sigma * sigma));
    for (double &v : k) v /= ks;
    // Windows inside the image; a small image takes its one window, clamped at the borders.
    int x0 = std::min(r, w / 2), x1 = std::max(x0 + 1, w - r);
    int y0 = std::min(r, h / 2), y1 = std::max(y0 + 1, h - r);
    double total = 0;
    for (int c = 0; c < 3; ++c) {
        auto at = [&](const CompareImage &img, int x, int y) {
            x = std::clamp(x, 0, w - 1), y = std::clamp(y, 0, h - 1);
            return double(img.rgb[(size_t(y) * w + x) * 3 + c]);
        };
        double sum = 0;
        for (int y = y0; y < y1; ++y)
            for (int x = x0; x < x1; ++x) {
                double ma = 0, mb = 0, aa = 0, bb = 0, ab = 0;
                for (int j = -r; j <= r; ++j)
                    for (int i = -r; i <= r; ++i) {
                        double wt = k[i + r] * k[j + r];
                        double va = at(a, x + i, y + j), vb = at(b, x + i, y + j);
                        ma += wt * va, mb += wt * vb;
                        aa += wt * va * va, bb += wt * vb * vb, ab += wt * va * vb;
                    }
                double va = aa - ma * ma, vb = bb - mb * mb, cov = ab - ma * mb;
                sum += ((2 * ma * mb + C1) * (2 * cov + C2)) /
                       ((ma * ma + mb * mb + C1) * (va + vb + C2));
            }
        total += sum / (double(x1 - x0) * (y1 - y0));
    }
    return total / 3;
}

CompareMetrics compareImages(const CompareImage &test, const CompareImage &reference) {
    CompareMetrics m;
    size_t n = reference.rgb.size();
    double se = 0, rel = 0, ae = 0, worst = 0;
    for (size_t i = 0; i < n; ++i) {
        double a = test.rgb[i], b = reference.rgb[i], d = a - b;
        se += d * d;
        rel += d * d / (b * b + 0.01);
        ae += std::abs(d);
        worst = std::max(worst, std::abs(d));
    }
    m.rmse = std::sqrt(se / double(n));
    m.psnr = m.rmse > 0 ? 20 * std::log10(1 / m.rmse) : INFINITY;
    m.relmse = rel / double(n);
    m.mae = ae / double(n);
    m.maxAbs = worst;
    m.ssim = ssim(test, reference);
    FlipImage r{reference.width, reference.height, reference.rgb},
        t{test.width, test.height, test.rgb};
    // LDR FLIP: 8-bit inputs are sRGB; float inputs are taken as linear, clamped to [0, 1].
    m.flipMap = flipErrorMap(r, t, reference.eightBit && test.eightBit);
    double fs = 0;
    for (float v : m.flipMap) fs += v;
    m.flip = fs / double(m.flipMap.size());
    return m;
}

bool writeErrorImage(const std::string &path, const CompareMetrics &m, int width, int height,
                     std::string *error) {
    Image map, coloured;
    map.width = width, map.height = height;
    map.channels = {"Y"};
    map.types = {PixelType::Float};
    map.pixels = m.flipMap;
    *error = withImageLibrary([&](ImageLibrary &l) { return l.colorMap(map, "magma", coloured); });
    if (error->empty()) *error = writeImageFile(path, "", coloured);
    return error->empty();
}

}  // namespace penumbra
