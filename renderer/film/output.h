// Writes a Display from the film: channels by mode, exposure, quantize and dither; TIFF, PNG,
// OpenEXR (renderer/image), and depth files (zfile, shadow) with their camera matrices.
#pragma once

#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "renderer/film/film.h"
#include "renderer/scene/options.h"
#include "renderer/util/diagnostics.h"

namespace penumbra {

// What every image of a frame records besides its pixels.
struct FrameMetadata {
    Mat4 cameraFromWorld{1.0};
    Mat4 screenFromWorld{1.0};  // NDC-style screen space of the shadow lookup
    PixelRect crop;             // the CropWindow's pixels: an OpenEXR file's data window
    int frame = 0;
    uint64_t seed = 0;
    std::string hider = "hidden", commit;
    std::string fingerprint;  // frameFingerprint: what the pixels follow from
};

// The fingerprint a finished image was written with ("penumbra:fingerprint", or its words in
// the ImageDescription for TIFF), or "" when the file is missing, unreadable or has none.
std::string readFingerprint(const std::string &name);

// Channel names a Display mode asks for ("rgba", "z", "N", "float myval", ...).
std::vector<std::string> displayChannels(const std::string &mode);
bool isFileDisplayType(const std::string &type);
bool isDepthDisplayType(const std::string &type);
bool isDeepDisplayType(const std::string &type);  // "deepexr": OpenEXR deep scanlines
// The file format a display writes: "openexr", "png" or "tiff", by its type, else its extension.
std::string displayFormat(const DisplaySpec &display);

// Throws RibError at the Display when its file cannot be written (a missing or read-only
// folder, a directory in its place): checked before the frame renders.
void checkDisplayWritable(const DisplaySpec &display);

// Writes the frame's displays: several naming one OpenEXR file become its layers. A mode it
// cannot write warns and is skipped; a file that cannot be written is a RibError.
void writeDisplays(const std::vector<DisplaySpec> &displays, const Film &film,
                   const Options &options, const FrameMetadata &meta, Diagnostics &diagnostics);

// The same files, written while the frame renders where they can be: streamed, an OpenEXR, PNG
// or TIFF file takes each run of rows once they are final (ScanlineWriter), while other buckets
// still render (so compressing it costs the frame no serial time, and only a band of its pixels
// is held at a time); deep files are written whole by finish().
// Streamed files have no name until finish() gives them theirs (UnnamedFile): a frame that stops
// (an error, a failed display, a kill) leaves no file behind.
class DisplayWriter {
  public:
    DisplayWriter(const std::vector<DisplaySpec> &displays, const Film &film,
                  const Options &options, const FrameMetadata &meta, Diagnostics &diagnostics,
                  bool stream);
    ~DisplayWriter();
    // The film's rows [y0, y1) hold their final values. Any thread, any order; the rows that now
    // follow the written ones are written by this thread, or by the one already writing.
    void rowsFinal(int y0, int y1);
    // Writes what is left of every file (all rows final) and puts it in place.
    void finish();
    // The most bytes of pixels its files held at once (a streamed file holds a band; a file
    // written whole, its image).
    uint64_t peakBytes() const { return peakBytes_; }

  private:
    struct Files;
    const Film &film_;
    const Options &options_;
    FrameMetadata meta_;
    std::unique_ptr<Files> files_;
    std::mutex mutex_;
    std::vector<char> rowFinal_;
    bool writing_ = false, failed_ = false;
    uint64_t peakBytes_ = 0;  // (changed only by the one thread writing)
    void measure();
};

}  // namespace penumbra
