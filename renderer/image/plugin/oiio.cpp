// The image library plugin: Penumbra's ImageLibrary on OpenImageIO, built as a module that the
// renderer loads only when a frame needs it (imagelibrary.h).
#include <OpenImageIO/Imath.h>
#include <OpenImageIO/deepdata.h>
#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>
#include <OpenImageIO/imageio.h>
#include <OpenImageIO/texture.h>

#include <algorithm>
#include <sstream>

#include "renderer/image/imagelibrary.h"

namespace penumbra {

namespace {

OIIO::TypeDesc typeOf(PixelType t) {
    switch (t) {
        case PixelType::UInt8:
            return OIIO::TypeDesc::UINT8;
        case PixelType::UInt16:
            return OIIO::TypeDesc::UINT16;
        case PixelType::Half:
            return OIIO::TypeDesc::HALF;
        default:
            return OIIO::TypeDesc::FLOAT;
    }
}

PixelType pixelTypeOf(OIIO::TypeDesc t) {
    if (t == OIIO::TypeDesc::UINT8) return PixelType::UInt8;
    if (t == OIIO::TypeDesc::UINT16) return PixelType::UInt16;
    if (t == OIIO::TypeDesc::HALF) return PixelType::Half;
    return PixelType::Float;
}

OIIO::ImageSpec specOf(const Image &image) {
    int nch = image.channelCount();
    OIIO::TypeDesc type = typeOf(image.types.empty() ? PixelType::Float : image.types[0]);
    OIIO::ImageSpec spec(image.width, image.height, nch, type);
    spec.x = image.x, spec.y = image.y;
    spec.full_x = spec.full_y = 0;
    spec.full_width = image.fullWidth ? image.fullWidth : image.width;
    spec.full_height = image.fullHeight ? image.fullHeight : image.height;
    bool mixed = false;
    for (PixelType t : image.types) mixed = mixed || typeOf(t) != type;
    for (int c = 0; c < nch; ++c) spec.channelnames[size_t(c)] = image.channels[size_t(c)];
    if (mixed)
        for (PixelType t : image.types) spec.channelformats.push_back(typeOf(t));
    spec.alpha_channel = image.channelIndex("A");
    spec.z_channel = image.channelIndex("Z");
    spec.deep = image.deep();
    for (const auto &[name, value] : image.attributes.text) spec.attribute(name, value);
    for (const auto &[name, value] : image.attributes.ints) spec.attribute(name, value);
    for (const auto &[name, value] : image.attributes.floats) {
        OIIO::TypeDesc t = value.size() == 16 ? OIIO::TypeMatrix
                           : value.size() == 1
                               ? OIIO::TypeFloat
                               : OIIO::TypeDesc(OIIO::TypeDesc::FLOAT, int(value.size()));
        spec.attribute(name, t, value.data());
    }
    return spec;
}

void attributesOf(const OIIO::ImageSpec &spec, ImageAttributes &out) {
    for (const OIIO::ParamValue &p : spec.extra_attribs) {
        OIIO::TypeDesc t = p.type();
        std::string name = p.name().string();
        if (t == OIIO::TypeString) {
            out.text[name] = p.get_string();
        } else if (t == OIIO::TypeInt) {
            out.ints[name] = p.get_int();
        } else if (t.basetype == OIIO::TypeDesc::FLOAT) {
            const float *v = static_cast<const float *>(p.data());
            out.floats[name].assign(v, v + t.numelements() * t.aggregate);
        }
    }
}

class OiioTextures final : public TextureCache {
  public:
    // OIIO's shared system: destroying a private one is a sized-delete mismatch inside OIIO
    // 2.4 (fuzz finding 02).
    OiioTextures() : system_(OIIO::TextureSystem::create(true)) {
        system_->attribute("automip", 1);
    }
    void *handle(const std::string &path) override {
        return system_->get_texture_handle(OIIO::ustring(path));
    }
    bool texture(void *handle, float s, float t, float dsdx, float dtdx, float dsdy, float dtdy,
                 int nchannels, float *out, std::string *error) override {
        OIIO::TextureOpt opt;
        opt.swrap = opt.twrap = OIIO::TextureOpt::WrapPeriodic;
        bool ok = system_->texture(static_cast<OIIO::TextureSystem::TextureHandle *>(handle),
                                   system_->get_perthread_info(), opt, s, t, dsdx, dtdx, dsdy, dtdy,
                                   nchannels, out);
        if (!ok) *error = system_->geterror();
        return ok;
    }
    bool environment(void *handle, const float R[3], const float dRdx[3], const float dRdy[3],
                     int nchannels, float *out, std::string *error) override {
        OIIO::TextureOpt opt;
        Imath::V3f r(R[0], R[1], R[2]), rx(dRdx[0], dRdx[1], dRdx[2]),
            ry(dRdy[0], dRdy[1], dRdy[2]);
        bool ok =
            system_->environment(static_cast<OIIO::TextureSystem::TextureHandle *>(handle),
                                 system_->get_perthread_info(), opt, r, rx, ry, nchannels, out);
        if (!ok) *error = system_->geterror();
        return ok;
    }
    void reset(double cacheMB) override {
        system_->invalidate_all(true);
        limit(cacheMB);
    }
    void limit(double cacheMB) override { system_->attribute("max_memory_MB", float(cacheMB)); }
    uint64_t bytes() override {
        long long used = 0;
        if (!system_->getattribute("stat:cache_memory_used", OIIO::TypeDesc::INT64, &used))
            used = 0;
        return uint64_t(std::max(0ll, used));
    }

  private:
    OIIO::TextureSystem *system_;  // shared, never destroyed: it lives as long as the process
};

class OiioLibrary final : public ImageLibrary {
  public:
    std::string write(const std::string &path, const std::string &format,
                      const Image &image) override {
        OIIO::ImageSpec spec = specOf(image);
        auto out = OIIO::ImageOutput::create(format);
        if (!out) return OIIO::geterror();
        if (!out->open(path, spec)) return out->geterror();
        bool ok;
        if (image.deep()) {
            OIIO::DeepData deep;
            deep.init(spec);
            int nch = image.channelCount();
            size_t at = 0;
            for (size_t pixel = 0; pixel < image.deepCounts.size(); ++pixel) {
                int n = int(image.deepCounts[pixel]);
                deep.set_samples(int64_t(pixel), n);
                for (int k = 0; k < n; ++k)
                    for (int c = 0; c < nch; ++c)
                        deep.set_deep_value(int64_t(pixel), c, k, image.pixels[at++]);
            }
            ok = out->write_deep_image(deep);
        } else {
            ok = out->write_image(OIIO::TypeDesc::FLOAT, image.pixels.data());
        }
        ok = out->close() && ok;
        if (!ok) {
            std::string e = out->geterror();
            return e.empty() ? "the write failed" : e;
        }
        return "";
    }

    std::string read(const std::string &path, Image &image, const ReadOptions &opt) override {
        OIIO::ImageSpec config;
        if (opt.unassociated) config.attribute("oiio:UnassociatedAlpha", 1);
        auto in = OIIO::ImageInput::open(path, &config);
        if (!in) {
            std::string e = OIIO::geterror();
            return e.empty() ? "cannot read it as an image" : e;
        }
        const OIIO::ImageSpec &spec = in->spec();
        image = Image{};
        image.width = spec.width, image.height = spec.height;
        image.x = spec.x, image.y = spec.y;
        image.fullWidth = spec.full_width, image.fullHeight = spec.full_height;
        for (int c = 0; c < spec.nchannels; ++c) {
            image.channels.push_back(spec.channel_name(c));
            image.types.push_back(pixelTypeOf(spec.channelformat(c)));
        }
        attributesOf(spec, image.attributes);
        if (opt.pixels) {
            if (spec.deep) return "it is a deep image";
            image.pixels.resize(size_t(spec.width) * spec.height * size_t(spec.nchannels));
            if (!in->read_image(0, 0, 0, spec.nchannels, OIIO::TypeDesc::FLOAT,
                                image.pixels.data())) {
                std::string e = in->geterror();
                return e.empty() ? "cannot read its pixels" : e;
            }
        }
        in->close();
        return "";
    }

    std::string makeTexture(TextureKind kind, const std::string &in, const std::string &out,
                            const std::string &wrapModes) override {
        OIIO::ImageSpec config;
        config.tile_width = config.tile_height = 64;
        // Whatever the name (.tex, .shad, .env), the texture is a tiled, mipmapped TIFF.
        config.attribute("maketx:fileformatname", "tiff");
        if (!wrapModes.empty()) config.attribute("wrapmodes", wrapModes);
        auto mode = kind == TextureKind::LatLong  ? OIIO::ImageBufAlgo::MakeTxEnvLatl
                    : kind == TextureKind::Shadow ? OIIO::ImageBufAlgo::MakeTxShadow
                                                  : OIIO::ImageBufAlgo::MakeTxTexture;
        std::stringstream log;
        if (OIIO::ImageBufAlgo::make_texture(mode, in, out, config, &log)) return "";
        std::string e = OIIO::geterror();
        return e.empty() ? "the conversion failed" : e;
    }

    std::string colorMap(const Image &scalar, const std::string &map, Image &rgb) override {
        OIIO::ImageBuf buf(OIIO::ImageSpec(scalar.width, scalar.height, 1, OIIO::TypeDesc::FLOAT));
        buf.set_pixels(OIIO::ROI::All(), OIIO::TypeDesc::FLOAT, scalar.pixels.data());
        OIIO::ImageBuf coloured = OIIO::ImageBufAlgo::color_map(buf, 0, map);
        if (coloured.has_error()) return coloured.geterror();
        rgb = Image{};
        rgb.width = scalar.width, rgb.height = scalar.height;
        rgb.channels = {"R", "G", "B"};
        rgb.types.assign(3, PixelType::Float);
        rgb.pixels.resize(size_t(rgb.width) * rgb.height * 3);
        coloured.get_pixels(OIIO::ROI::All(), OIIO::TypeDesc::FLOAT, rgb.pixels.data());
        return "";
    }

    TextureCache &textures() override { return textures_; }

  private:
    OiioTextures textures_;
};

}  // namespace

}  // namespace penumbra

extern "C" __attribute__((visibility("default"))) penumbra::ImageLibrary *penumbraImageLibrary(
    int version) {
    if (version != penumbra::imagePluginVersion) return nullptr;
    static penumbra::OiioLibrary library;
    return &library;
}
