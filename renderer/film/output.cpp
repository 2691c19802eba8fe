#include "renderer/film/output.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include <filesystem>
#include <glm/gtc/type_ptr.hpp>
#include <sstream>

#include <tbb/parallel_for.h>

#include "renderer/image/imagefile.h"
#include "renderer/image/scanlinewriter.h"
#include "renderer/image/unnamedfile.h"
#include "renderer/util/bytes.h"
#include "renderer/util/random.h"

namespace penumbra {

std::vector<std::string> displayChannels(const std::string &mode) {
    std::string m = mode;
    // "float myval" / "color Cs": an output variable with its type in front.
    if (size_t sp = m.rfind(' '); sp != std::string::npos) m = m.substr(sp + 1);
    std::vector<std::string> out;
    bool simple = !m.empty() && m.find_first_not_of("rgbaz") == std::string::npos;
    if (simple) {
        for (char c : m) out.push_back(std::string(1, c));
        return out;
    }
    out.push_back(m);
    return out;
}

bool isFileDisplayType(const std::string &t) {
    return t == "file" || t == "tiff" || t == "png" || t == "openexr" || t == "exr" ||
           t == "zfile" || t == "shadow" || isDeepDisplayType(t);
}
bool isDeepDisplayType(const std::string &t) { return t == "deepexr"; }
bool isDepthDisplayType(const std::string &t) { return t == "zfile" || t == "shadow"; }

std::string displayFormat(const DisplaySpec &d) {
    std::string ext = std::filesystem::path(d.name).extension().string();
    for (char &c : ext) c = char(std::tolower(c));
    if (d.type == "openexr" || d.type == "exr" || isDeepDisplayType(d.type)) return "openexr";
    if (d.type == "png") return "png";
    if (d.type == "tiff" || isDepthDisplayType(d.type)) return "tiff";
    if (ext == ".exr") return "openexr";
    if (ext == ".png") return "png";
    return "tiff";
}

void checkDisplayWritable(const DisplaySpec &d) {
    namespace fs = std::filesystem;
    std::error_code ec;
    fs::path file(d.name), dir = fs::path(d.name).parent_path();
    if (dir.empty()) dir = ".";
    auto fail = [&](const std::string &why) {
        throw RibError(d.where, "cannot write display \"" + d.name + "\": " + why);
    };
    if (d.name.empty()) fail("no file name");
    if (!fs::is_directory(dir, ec)) fail("folder \"" + dir.string() + "\" does not exist");
    if (access(dir.c_str(), W_OK) != 0) fail("folder \"" + dir.string() + "\" is not writable");
    if (fs::is_directory(file, ec)) fail("it is a directory");
    if (fs::exists(file, ec) && access(file.c_str(), W_OK) != 0) fail("the file is read-only");
}

namespace {

// One channel of an image: where it comes from in a film pixel, its name, whether exposure
// applies, and its quantization (one per display).
struct OutChannel {
    int source = 0;
    std::string name;
    bool exposed = false;
    Quantize quantize;
    PixelType type = PixelType::Float;
};

// Quantization of display d: its own, else the option for its kind; EXR and depth stay float.
Quantize quantizeFor(const DisplaySpec &d, const std::vector<std::string> &wanted,
                     const std::string &format, const Film &film, const Options &options) {
    bool depthFile = isDepthDisplayType(d.type);
    bool onlyDepth = wanted.size() == 1 && wanted[0] == "z";
    auto aovIt = options.aovQuantize.find(wanted[0]);
    const Quantize *aov = aovIt != options.aovQuantize.end() ? &aovIt->second : nullptr;
    Quantize q = options.colorQuantize;
    if (d.quantizeSet)
        q = d.quantize;
    else if (depthFile || onlyDepth)
        q = options.depthQuantize;
    else if (aov && wanted.size() == 1 && film.layout().find(wanted[0]) &&
             film.layout().find(wanted[0])->components == 1)
        q = *aov;  // a single-channel output variable keeps its Quantize, even in EXR
    else if (format == "openexr")
        q = Quantize{0, 0, 0, 0};
    else if (aov && film.layout().find(wanted[0]))
        q = *aov;
    if (format == "png" && q.isFloat()) q = options.colorQuantize;  // PNG holds no floats
    return q;
}

// The channels display d adds to its image, output variables named as layers (Cs.R, N.x).
// False (after a warning) for a mode it cannot write.
bool channelsOf(const DisplaySpec &d, const Film &film, const Options &options,
                const std::string &format, std::vector<OutChannel> &out, Diagnostics &diagnostics) {
    bool depthFile = isDepthDisplayType(d.type);
    std::vector<std::string> wanted =
        depthFile ? std::vector<std::string>{"z"} : displayChannels(d.mode);
    Quantize q = quantizeFor(d, wanted, format, film, options);
    PixelType type = q.isFloat()    ? (d.half ? PixelType::Half : PixelType::Float)
                     : q.max <= 255 ? PixelType::UInt8
                                    : PixelType::UInt16;
    std::string declared =
        d.mode.rfind(' ') == std::string::npos ? "" : d.mode.substr(0, d.mode.rfind(' '));
    for (const std::string &c : wanted) {
        OutChannel ch;
        ch.quantize = q, ch.type = type;
        if (c == "r" || c == "g" || c == "b" || c == "a" || c == "z") {
            ch.source = c == "r" ? 0 : c == "g" ? 1 : c == "b" ? 2 : c == "a" ? 3 : 4;
            ch.name = c == "z" ? "Z" : std::string(1, char(std::toupper(c[0])));
            ch.exposed = ch.source < 3;
            out.push_back(ch);
            continue;
        }
        const ChannelLayout::Aov *aov = film.layout().find(c);
        if (!aov) {
            diagnostics.warningOnce(
                "aov:" + c, d.where,
                "Display \"" + d.name + "\": unknown output variable \"" + c + "\"");
            return false;
        }
        // Colours as compositors name layers (Cs.R), geometry by axis (N.x).
        bool color = c == "Ci" || c == "Cs" || c == "Os" || c == "Oi" ||
                     declared.find("color") != std::string::npos;
        for (int k = 0; k < aov->components; ++k) {
            ch.source = 5 + aov->offset + k;
            if (aov->components == 1)
                ch.name = c;
            else if (aov->components == 3)
                ch.name = c + "." + (color ? "RGB"[k] : "xyz"[k]);
            else
                ch.name = c + "." + std::to_string(k);
            out.push_back(ch);
        }
    }
    return true;
}

std::vector<float> rowMajor(const Mat4 &m) {
    // Files hold row-vector matrices: RenderMan's convention, glm's storage order.
    std::vector<float> v(16);
    for (int i = 0; i < 16; ++i) v[size_t(i)] = float(glm::value_ptr(m)[i]);
    return v;
}

void write(const std::string &name, const std::string &format, const Image &image,
           const SourceLocation &where) {
    std::string error = writeImageFile(name, format, image);
    if (!error.empty()) throw RibError(where, "cannot write display \"" + name + "\": " + error);
}

// One file of the frame's displays: its channels, the film's pixels it holds (OpenEXR keeps the
// crop window as its data window; other formats the full frame), and its image.
struct ImageFile {
    DisplaySpec display;  // the first of the displays it holds
    std::string format;
    std::vector<OutChannel> channels;
    bool deep = false;
    PixelRect rect;
    Image image;
    int rowsConverted = 0;  // image rows filled from the film so far
    int bandStart = 0;      // the first image row that image.pixels holds
    // An OpenEXR, PNG or TIFF file takes its rows as they become final, into a file without a
    // name.
    std::unique_ptr<UnnamedFile> unnamed;
    std::unique_ptr<ScanlineWriter> stream;
};

// The image's size, channels and attributes: what the file records besides its pixels (which a
// streamed file holds only a band of at a time).
void describeImage(ImageFile &file, const Film &film, const Options &options,
                   const FrameMetadata &meta) {
    PixelRect rect{0, 0, film.width(), film.height()};
    if (file.format == "openexr" && !meta.crop.empty()) rect = meta.crop;
    file.rect = rect;
    int w = rect.width(), h = rect.height();
    Image &image = file.image;
    image.width = w, image.height = h;
    image.x = rect.x0, image.y = rect.y0;
    image.fullWidth = film.width(), image.fullHeight = film.height();
    for (const OutChannel &c : file.channels) {
        image.channels.push_back(c.name);
        image.types.push_back(c.type);
    }
    ImageAttributes &attr = image.attributes;
    if (!file.display.compression.empty()) attr.text["compression"] = file.display.compression;
    attr.text["Software"] = "Penumbra " PENUMBRA_VERSION;
    // The camera, always (depth maps need it; compositors use it), and how the frame was made.
    attr.floats["worldtocamera"] = rowMajor(meta.cameraFromWorld);
    attr.floats["worldtoscreen"] = rowMajor(meta.screenFromWorld);
    attr.ints["penumbra:frame"] = meta.frame;
    attr.text["penumbra:seed"] = std::to_string(meta.seed);
    attr.text["penumbra:pixelsamples"] =
        std::to_string(options.pixelSamplesX) + " " + std::to_string(options.pixelSamplesY);
    attr.floats["penumbra:shutter"] = {options.shutterOpen, options.shutterClose};
    attr.text["penumbra:hider"] = meta.hider;
    if (!meta.commit.empty()) attr.text["penumbra:commit"] = meta.commit;
    if (!meta.fingerprint.empty()) attr.text["penumbra:fingerprint"] = meta.fingerprint;
    // The same in words, for formats that keep no attributes of their own (TIFF).
    std::ostringstream about;
    about << "Penumbra " PENUMBRA_VERSION << (meta.commit.empty() ? "" : " " + meta.commit)
          << ": frame " << meta.frame << ", PixelSamples " << options.pixelSamplesX << " "
          << options.pixelSamplesY << ", Shutter " << options.shutterOpen << " "
          << options.shutterClose << ", seed " << meta.seed << ", hider " << meta.hider;
    if (!meta.fingerprint.empty()) about << ", fingerprint " << meta.fingerprint;
    attr.text["ImageDescription"] = about.str();
}

// Image rows [r0, r1) from the film: exposure, quantization and dither, each pixel on its own.
// In parallel, or on this thread alone (a bucket thread streaming rows: the others render).
// Into the image's band of pixels from row file.bandStart.
void convertRows(ImageFile &file, const Film &film, const Options &options,
                 const FrameMetadata &meta, int r0, int r1, bool parallel) {
    const int nch = int(file.channels.size()), w = file.rect.width();
    const PixelRect &rect = file.rect;
    std::vector<float> &pixels = file.image.pixels;
    auto row = [&](int y) {
        for (int x = 0; x < w; ++x) {
            int fx = rect.x0 + x, fy = rect.y0 + y;
            const float *p = film.pixel(fx, fy);
            for (int c = 0; c < nch; ++c) {
                const OutChannel &ch = file.channels[size_t(c)];
                float v = p[ch.source];
                if (ch.source == 4 && std::isinf(v)) v = std::numeric_limits<float>::max();
                if (ch.exposed) {
                    // Exposure: gain, then gamma, on colour only.
                    v *= options.gain;
                    if (options.gamma != 1 && v > 0) v = std::pow(v, 1 / options.gamma);
                }
                const Quantize &q = ch.quantize;
                if (!q.isFloat()) {
                    Rng rng(hashValues(uint64_t(fx), uint64_t(fy), uint64_t(c), meta.seed));
                    float dither = q.dither * (2 * rng.uniform() - 1);
                    v = std::round(q.zero + (q.one - q.zero) * v + dither);
                    v = std::clamp(v, q.min, q.max);
                    if (ch.type == PixelType::UInt8)
                        v /= 255.0f;
                    else if (ch.type == PixelType::UInt16)
                        v /= 65535.0f;
                }
                pixels[(size_t(y - file.bandStart) * w + x) * nch + c] = v;
            }
        }
    };
    if (parallel)
        tbb::parallel_for(r0, r1, row);
    else
        for (int y = r0; y < r1; ++y) row(y);
    file.rowsConverted = std::max(file.rowsConverted, r1);
}

// A streamed file that cannot be written: it goes (it has no name), the display's error is thrown.
[[noreturn]] void fail(ImageFile &file, const std::string &why) {
    file.stream.reset();
    file.unnamed.reset();
    throw RibError(file.display.where,
                   "cannot write display \"" + file.display.name + "\": " + why);
}

// The next band of a streamed file, rows [rowsConverted, end): converted and written.
void streamRows(ImageFile &file, const Film &film, const Options &options,
                const FrameMetadata &meta, int end, bool parallel) {
    const int start = file.rowsConverted;
    file.bandStart = start;
    const size_t values = size_t(end - start) * size_t(file.image.width) * file.channels.size();
    file.image.pixels.reserve(values);  // (exactly the largest band, not a vector's growth)
    file.image.pixels.resize(values);
    convertRows(file, film, options, meta, start, end, parallel);
    try {
        file.stream->writeRows(file.image.pixels.data(), end - start);
    } catch (const std::exception &e) {
        fail(file, e.what());
    }
}

// An OpenEXR deep image of every sample each pixel saw, front to back. A pixel's samples lie
// side by side, not behind one another: each takes its share (1/N) of the pixel, divided by
// what the nearer ones leave, so that compositing them "over" (as flattening does) adds their
// shares back up: the flattened pixel is the box-filtered average of its samples.
void writeDeepImage(const std::string &name, const std::string &compression, const Film &film,
                    const Options &options, const FrameMetadata &meta,
                    const SourceLocation &where) {
    int w = film.width(), h = film.height();
    Image image;
    image.width = w, image.height = h;
    image.channels = {"R", "G", "B", "A", "Z"};
    image.types.assign(5, PixelType::Float);
    ImageAttributes &attr = image.attributes;
    attr.text["compression"] = compression.empty() ? "zips" : compression;
    attr.text["Software"] = "Penumbra " PENUMBRA_VERSION;
    attr.floats["worldtocamera"] = rowMajor(meta.cameraFromWorld);
    attr.floats["worldtoscreen"] = rowMajor(meta.screenFromWorld);
    attr.ints["penumbra:frame"] = meta.frame;
    if (!meta.fingerprint.empty()) attr.text["penumbra:fingerprint"] = meta.fingerprint;
    image.deepCounts.resize(size_t(w) * h);
    float share = 1.0f / float(film.samplesPerPixel());
    std::vector<DeepSample> sorted;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            int64_t pixel = int64_t(y) * w + x;
            sorted = film.deepSamples(x, y);
            std::stable_sort(sorted.begin(), sorted.end(),
                             [](const DeepSample &a, const DeepSample &b) { return a.z < b.z; });
            image.deepCounts[size_t(pixel)] = uint32_t(sorted.size());
            float covered = 0;  // of the pixel, by the nearer samples
            for (size_t k = 0; k < sorted.size(); ++k) {
                const DeepSample &s = sorted[k];
                float left = std::max(1 - covered, 1e-6f), scale = share * options.gain / left;
                float c[3] = {s.r, s.g, s.b};
                for (int i = 0; i < 3; ++i) image.pixels.push_back(c[i] * scale);
                image.pixels.push_back(std::min(s.a * share / left, 1.0f));
                image.pixels.push_back(s.z);
                covered += s.a * share;
            }
        }
    write(name, "openexr", image, where);
}

}  // namespace

struct DisplayWriter::Files {
    std::vector<ImageFile> files;
};

DisplayWriter::DisplayWriter(const std::vector<DisplaySpec> &displays, const Film &film,
                             const Options &options, const FrameMetadata &meta,
                             Diagnostics &diagnostics, bool stream)
    : film_(film),
      options_(options),
      meta_(meta),
      files_(std::make_unique<Files>()),
      rowFinal_(size_t(film.height()), 0) {
    // Displays naming one OpenEXR file become its channels, in order; the first display's
    // compression holds for the file. Other formats hold one display each.
    std::vector<bool> done(displays.size(), false);
    for (size_t i = 0; i < displays.size(); ++i) {
        if (done[i]) continue;
        const DisplaySpec &first = displays[i];
        ImageFile file;
        file.display = first;
        if (isDeepDisplayType(first.type)) {
            done[i] = true;
            if (first.mode != "rgba" && first.mode != "rgbaz" && first.mode != "rgb")
                diagnostics.warningOnce(
                    "deepmode:" + first.mode, first.where,
                    "deep displays hold R G B A Z; mode \"" + first.mode + "\" ignored");
            file.deep = true;
            files_->files.push_back(std::move(file));
            continue;
        }
        std::string format = displayFormat(first);
        std::vector<OutChannel> &channels = file.channels;
        std::vector<size_t> members{i};
        if (format == "openexr")
            for (size_t j = i + 1; j < displays.size(); ++j)
                if (displays[j].name == first.name && displayFormat(displays[j]) == "openexr" &&
                    !isDeepDisplayType(displays[j].type))
                    members.push_back(j);
        for (size_t j = i + 1; j < displays.size() && format != "openexr"; ++j)
            if (displays[j].name == first.name)
                diagnostics.warningOnce("sharedfile:" + first.name, displays[j].where,
                                        "displays share \"" + first.name +
                                            "\"; only OpenEXR files hold several, so the "
                                            "last one written wins");
        for (size_t j : members) {
            done[j] = true;
            std::vector<OutChannel> own;
            if (!channelsOf(displays[j], film, options, format, own, diagnostics)) continue;
            for (OutChannel &c : own) {
                bool taken = false;
                for (const OutChannel &k : channels) taken = taken || k.name == c.name;
                if (taken) {
                    diagnostics.warningOnce(
                        "dupchannel:" + first.name + c.name, displays[j].where,
                        "channel \"" + c.name + "\" is already in \"" + first.name + "\"; skipped");
                    continue;
                }
                channels.push_back(c);
            }
        }
        if (channels.empty()) continue;
        file.format = format;
        describeImage(file, film, options, meta);
        files_->files.push_back(std::move(file));
    }
    for (ImageFile &file : files_->files) {
        if (!stream || file.deep || !streamsFormat(file.format)) continue;
        // Where the file system makes no unnamed file, the image is written whole at the end.
        file.unnamed = std::make_unique<UnnamedFile>(file.display.name);
        if (!file.unnamed->valid()) {
            file.unnamed.reset();
            continue;
        }
        try {
            // The other buckets go on while one thread writes: it compresses alone.
            file.stream =
                openScanlineWriter(file.format, file.display.name, file.image, file.unnamed->fd());
        } catch (const std::exception &e) {
            fail(file, e.what());
        }
    }
    // A file written whole holds all its rows; a streamed one, each band as it goes.
    for (ImageFile &file : files_->files)
        if (!file.deep && !file.stream)
            file.image.pixels.resize(size_t(file.image.width) * size_t(file.image.height) *
                                     file.channels.size());
    measure();
}

void DisplayWriter::measure() {
    uint64_t bytes = 0;
    for (const ImageFile &file : files_->files) bytes += heapBytes(file.image.pixels);
    peakBytes_ = std::max(peakBytes_, bytes);
}

// (An unfinished file has no name: closing it leaves nothing.)
DisplayWriter::~DisplayWriter() = default;

void DisplayWriter::rowsFinal(int y0, int y1) {
    {
        std::lock_guard lock(mutex_);
        for (int y = std::max(y0, 0); y < std::min(y1, film_.height()); ++y)
            rowFinal_[size_t(y)] = 1;
        // One thread writes at a time; the one writing takes these rows before it stops.
        if (writing_ || failed_) return;
        writing_ = true;
    }
    try {
        while (true) {
            // Each streamed file's next run of final rows, found under the lock.
            std::vector<std::pair<ImageFile *, int>> runs;
            {
                std::lock_guard lock(mutex_);
                for (ImageFile &file : files_->files) {
                    if (!file.stream) continue;
                    int end = file.rowsConverted;
                    while (end < file.image.height && rowFinal_[size_t(file.rect.y0 + end)]) ++end;
                    if (end > file.rowsConverted) runs.emplace_back(&file, end);
                }
                if (runs.empty()) {
                    writing_ = false;
                    return;
                }
            }
            for (auto [file, end] : runs) streamRows(*file, film_, options_, meta_, end, false);
            measure();
        }
    } catch (...) {
        std::lock_guard lock(mutex_);
        writing_ = false, failed_ = true;
        throw;
    }
}

void DisplayWriter::finish() {
    for (ImageFile &file : files_->files) {
        const DisplaySpec &d = file.display;
        if (file.deep) {
            writeDeepImage(d.name, d.compression, film_, options_, meta_, d.where);
            continue;
        }
        if (!file.stream) {
            convertRows(file, film_, options_, meta_, file.rowsConverted, file.image.height, true);
            write(d.name, file.format, file.image, d.where);
            continue;
        }
        if (file.rowsConverted < file.image.height)
            streamRows(file, film_, options_, meta_, file.image.height, true);
        measure();
        try {
            file.stream->close();
        } catch (const std::exception &e) {
            fail(file, e.what());
        }
        file.stream.reset();
        if (std::string why = file.unnamed->nameAs(d.name); !why.empty()) fail(file, why);
        file.unnamed.reset();
    }
}

void writeDisplays(const std::vector<DisplaySpec> &displays, const Film &film,
                   const Options &options, const FrameMetadata &meta, Diagnostics &diagnostics) {
    DisplayWriter writer(displays, film, options, meta, diagnostics, false);
    writer.finish();
}

}  // namespace penumbra

namespace penumbra {

std::string readFingerprint(const std::string &name) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(name, ec)) return "";
    Image image;
    ReadOptions header;
    header.pixels = false;
    // A file we did not write (or cannot read) is not finished, so it is rendered again.
    if (!readImageFile(name, image, header).empty()) return "";
    const std::string *fingerprint = image.attributes.findText("penumbra:fingerprint");
    if (fingerprint) return *fingerprint;
    const std::string *about = image.attributes.findText("ImageDescription");
    size_t at = about ? about->find("fingerprint ") : std::string::npos;
    return at != std::string::npos ? about->substr(at + 12, 16) : "";
}

}  // namespace penumbra
