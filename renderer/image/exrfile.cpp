#include "renderer/image/exrfile.h"

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfFloatAttribute.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfIO.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfIntAttribute.h>
#include <OpenEXR/ImfMatrixAttribute.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfStringAttribute.h>
#include <OpenEXR/ImfTestFile.h>
#include <OpenEXR/ImfThreading.h>
#include <OpenEXR/ImfVecAttribute.h>

#include <Imath/half.h>
#include <tbb/global_control.h>

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <stdexcept>

namespace penumbra {

namespace {

// OIIO's names for the attributes OpenEXR names itself.
const std::pair<const char *, const char *> renamed[] = {{"worldtocamera", "worldToCamera"},
                                                         {"worldtoscreen", "worldToScreen"},
                                                         {"ImageDescription", "comments"},
                                                         {"DateTime", "capDate"}};

std::string exrName(const std::string &name) {
    for (const auto &[oiio, exr] : renamed)
        if (name == oiio) return exr;
    return name;
}
std::string oiioName(const std::string &name) {
    for (const auto &[oiio, exr] : renamed)
        if (name == exr) return oiio;
    return name;
}

// A zlib level the writer picks when the name gives none: level 1 writes a float frame in about
// two thirds of the time of OpenEXR's 4, for files 3% larger (the bike, the static spheres).
constexpr int DefaultZipLevel = 1;

struct ExrCompression {
    Imf::Compression method = Imf::ZIP_COMPRESSION;  // OIIO's default, and an unknown name's
    int zipLevel = DefaultZipLevel;
};

// OIIO's names: "zip:4" is zip at zlib level 4 (zip and zips take a level).
ExrCompression compressionOf(const std::string &text) {
    ExrCompression c;
    const size_t colon = text.find(':');
    const std::string name = text.substr(0, colon);
    if (name == "none") c.method = Imf::NO_COMPRESSION;
    if (name == "rle") c.method = Imf::RLE_COMPRESSION;
    if (name == "zips") c.method = Imf::ZIPS_COMPRESSION;
    if (name == "piz") c.method = Imf::PIZ_COMPRESSION;
    if (name == "pxr24") c.method = Imf::PXR24_COMPRESSION;
    if (name == "b44") c.method = Imf::B44_COMPRESSION;
    if (name == "b44a") c.method = Imf::B44A_COMPRESSION;
    if (name == "dwaa") c.method = Imf::DWAA_COMPRESSION;
    if (name == "dwab") c.method = Imf::DWAB_COMPRESSION;
    if (colon != std::string::npos) {
        const int level = std::atoi(text.c_str() + colon + 1);
        if (level >= 1 && level <= 9) c.zipLevel = level;
    }
    return c;
}

Imath::M44f matrixOf(const std::vector<float> &v) {
    Imath::M44f m;
    for (int i = 0; i < 16; ++i) m[i / 4][i % 4] = v[size_t(i)];
    return m;
}

}  // namespace

// OpenEXR's output stream into a file descriptor the caller owns, through a buffer: the header's
// attributes and each chunk's own header are small writes.
class FdStream : public Imf::OStream {
  public:
    FdStream(int fd, const std::string &name) : Imf::OStream(name.c_str()), fd_(fd) {}
    void write(const char c[], int n) override {
        if (buffer_.size() + size_t(n) > Capacity) flush();
        if (size_t(n) > Capacity) {
            put(c, size_t(n), pos_);
            pos_ += uint64_t(n), start_ = pos_;
            return;
        }
        buffer_.insert(buffer_.end(), c, c + n);
        pos_ += uint64_t(n);
    }
    uint64_t tellp() override { return pos_; }
    void seekp(uint64_t pos) override {
        flush();
        pos_ = start_ = pos;
    }
    void flush() {
        if (!buffer_.empty()) put(buffer_.data(), buffer_.size(), start_);
        buffer_.clear();
        start_ = pos_;
    }

  private:
    void put(const char *p, size_t n, uint64_t at) {
        while (n > 0) {
            ssize_t k = ::pwrite(fd_, p, n, off_t(at));
            if (k < 0 && errno == EINTR) continue;
            if (k <= 0)
                throw std::runtime_error(std::string(fileName()) + ": " +
                                         std::strerror(k < 0 ? errno : ENOSPC));
            p += k, n -= size_t(k), at += uint64_t(k);
        }
    }
    static constexpr size_t Capacity = 1 << 16;
    int fd_;
    std::vector<char> buffer_;
    uint64_t pos_ = 0, start_ = 0;  // where the next byte goes; where the buffer's first does
};

struct ExrScanlineWriter::File {
    const Image &image;
    Imf::Header header;
    // OpenEXR writes a channel from a slice of its own type: half channels get a band of their
    // own.
    std::vector<std::vector<half>> halves;
    std::unique_ptr<FdStream> stream;  // (outlives `out`, which writes into it)
    std::unique_ptr<Imf::OutputFile> out;
    int rows = 0;

    File(const std::string &path, const Image &image, int threads, int fd) : image(image) {
        int w = image.width, h = image.height, nch = image.channelCount();
        int fw = image.fullWidth ? image.fullWidth : w,
            fh = image.fullHeight ? image.fullHeight : h;
        Imath::Box2i display(Imath::V2i(0, 0), Imath::V2i(fw - 1, fh - 1));
        Imath::Box2i data(Imath::V2i(image.x, image.y),
                          Imath::V2i(image.x + w - 1, image.y + h - 1));
        const std::string *compression = image.attributes.findText("compression");
        const ExrCompression method = compressionOf(compression ? *compression : "zip");
        header =
            Imf::Header(display, data, 1, Imath::V2f(0, 0), 1, Imf::INCREASING_Y, method.method);
        header.zipCompressionLevel() = method.zipLevel;
        halves.resize(size_t(nch));
        for (int c = 0; c < nch; ++c) {
            // OpenEXR holds half, float and uint: quantized channels become half, as in OIIO.
            bool full = image.types[size_t(c)] == PixelType::Float;
            header.channels().insert(image.channels[size_t(c)],
                                     Imf::Channel(full ? Imf::FLOAT : Imf::HALF));
        }
        for (const auto &[name, value] : image.attributes.text)
            if (name != "compression") header.insert(exrName(name), Imf::StringAttribute(value));
        for (const auto &[name, value] : image.attributes.ints)
            header.insert(exrName(name), Imf::IntAttribute(value));
        for (const auto &[name, value] : image.attributes.floats) {
            if (value.size() == 16)
                header.insert(exrName(name), Imf::M44fAttribute(matrixOf(value)));
            else if (value.size() == 2)
                header.insert(exrName(name), Imf::V2fAttribute(Imath::V2f(value[0], value[1])));
            else if (value.size() == 1)
                header.insert(exrName(name), Imf::FloatAttribute(value[0]));
        }
        if (threads > 0 && Imf::globalThreadCount() != threads) Imf::setGlobalThreadCount(threads);
        if (fd >= 0) {
            stream = std::make_unique<FdStream>(fd, path);
            out = std::make_unique<Imf::OutputFile>(*stream, header, threads);
        } else {
            out = std::make_unique<Imf::OutputFile>(path.c_str(), header, threads);
        }
    }

    void writeRows(const float *band, int count) {
        const size_t w = size_t(image.width), nch = size_t(image.channelCount());
        // The band's rows of the data window: its slices start where OpenEXR expects row `rows`.
        Imath::Box2i window(Imath::V2i(image.x, image.y + rows),
                            Imath::V2i(image.x + image.width - 1, image.y + rows + count - 1));
        Imf::FrameBuffer frame;
        for (size_t c = 0; c < nch; ++c) {
            const std::string &name = image.channels[c];
            if (image.types[c] == PixelType::Float) {
                frame.insert(name, Imf::Slice::Make(Imf::FLOAT, band + c, window,
                                                    sizeof(float) * nch, sizeof(float) * nch * w));
                continue;
            }
            std::vector<half> &hv = halves[c];
            hv.resize(w * size_t(count));
            for (size_t i = 0; i < hv.size(); ++i) hv[i] = half(band[i * nch + c]);
            frame.insert(name, Imf::Slice::Make(Imf::HALF, hv.data(), window, sizeof(half),
                                                sizeof(half) * w));
        }
        out->setFrameBuffer(frame);
        out->writePixels(count);
        rows += count;
    }
};

ExrScanlineWriter::ExrScanlineWriter(const std::string &path, const Image &image, int threads,
                                     int fd)
    : file_(std::make_unique<File>(path, image, threads, fd)) {}
ExrScanlineWriter::~ExrScanlineWriter() = default;
void ExrScanlineWriter::writeRows(const float *band, int count) {
    count = std::min(count, file_->image.height - file_->rows);
    if (count > 0) file_->writeRows(band, count);
}
void ExrScanlineWriter::close() {
    file_->out.reset();
    if (file_->stream) file_->stream->flush();
}

std::string writeExr(const std::string &path, const Image &image) {
    // Chunks compress on OpenEXR's threads, as many as the frame may use: while a frame is
    // written its bucket threads are idle (none: the caller compresses them itself).
    int threads =
        int(tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));
    return writeWhole(image, [&] {
        return std::make_unique<ExrScanlineWriter>(path, image, threads > 1 ? threads : 0);
    });
}

std::string readExrHeader(const std::string &path, Image &image) {
    try {
        Imf::InputFile in(path.c_str());
        const Imf::Header &header = in.header();
        image = Image{};
        Imath::Box2i data = header.dataWindow(), display = header.displayWindow();
        image.x = data.min.x, image.y = data.min.y;
        image.width = data.max.x - data.min.x + 1, image.height = data.max.y - data.min.y + 1;
        image.fullWidth = display.max.x - display.min.x + 1;
        image.fullHeight = display.max.y - display.min.y + 1;
        for (auto it = header.channels().begin(); it != header.channels().end(); ++it) {
            image.channels.push_back(it.name());
            image.types.push_back(it.channel().type == Imf::HALF ? PixelType::Half
                                                                 : PixelType::Float);
        }
        for (auto it = header.begin(); it != header.end(); ++it) {
            std::string name = oiioName(it.name());
            const Imf::Attribute &a = it.attribute();
            if (auto *s = dynamic_cast<const Imf::StringAttribute *>(&a))
                image.attributes.text[name] = s->value();
            else if (auto *i = dynamic_cast<const Imf::IntAttribute *>(&a))
                image.attributes.ints[name] = i->value();
            else if (auto *m = dynamic_cast<const Imf::M44fAttribute *>(&a)) {
                std::vector<float> v(16);
                for (int k = 0; k < 16; ++k) v[size_t(k)] = m->value()[k / 4][k % 4];
                image.attributes.floats[name] = v;
            }
        }
        return "";
    } catch (const std::exception &e) {
        return e.what();
    }
}

bool isExrFile(const std::string &path) { return Imf::isOpenExrFile(path.c_str()); }

}  // namespace penumbra
