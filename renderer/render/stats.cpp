#include "renderer/render/stats.h"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace penumbra {

namespace {

// A field of /proc/self/status given in kB ("VmHWM:", "VmRSS:"), in bytes; 0 when absent.
uint64_t statusBytes(const std::string &field) {
    std::ifstream in("/proc/self/status");
    for (std::string line; std::getline(in, line);)
        if (line.rfind(field, 0) == 0) return std::stoull(line.substr(field.size())) * 1024;
    return 0;
}

}  // namespace

uint64_t peakResidentBytes() { return statusBytes("VmHWM:"); }
uint64_t residentBytes() { return statusBytes("VmRSS:"); }

namespace {

// A JSON string literal: quotes, backslashes and control characters escaped.
std::string jsonString(const std::string &s) {
    std::string out = "\"";
    for (char c : s) {
        if (c == '"' || c == '\\') {
            out += '\\';
            out += c;
        } else if ((unsigned char)c < 0x20) {
            char hex[8];
            std::snprintf(hex, sizeof hex, "\\u%04x", c);
            out += hex;
        } else {
            out += c;
        }
    }
    return out + "\"";
}

}  // namespace

std::string statsJson(const std::vector<FrameStats> &frames, const SequenceStats *sequence) {
    std::ostringstream o;
    o.precision(6);
    o << "{\"frames\": [";
    for (size_t i = 0; i < frames.size(); ++i) {
        const FrameStats &f = frames[i];
        double eff = f.sampleTests ? double(f.sampleHits) / double(f.sampleTests) : 0;
        o << (i ? ", " : "") << "{\"frame\": " << f.frame << ", \"time_s\": {\"parse\": " << f.parse
          << ", \"dice\": " << f.dice << ", \"shade\": " << f.shade << ", \"hide\": " << f.hide
          << ", \"filter\": " << f.filter << ", \"output\": " << f.output
          << ", \"shadow_maps\": " << f.shadowMapSeconds
          << ", \"reflection_maps\": " << f.reflectionMapSeconds << ", \"total\": " << f.total
          << "}, \"counts\": {\"primitives\": " << f.primitives << ", \"grids\": " << f.grids
          << ", \"micropolygons\": " << f.micropolygons << ", \"shaded_points\": " << f.shadedPoints
          << ", \"samples\": " << f.samples << ", \"sample_tests\": " << f.sampleTests
          << ", \"sample_hits\": " << f.sampleHits << ", \"shadow_maps\": " << f.shadowMaps
          << ", \"reflection_maps\": " << f.reflectionMaps
          << ", \"procedurals_read\": " << f.proceduralsRead
          << ", \"procedurals_unread\": " << f.proceduralsUnread
          << ", \"shapes_reused\": " << f.shapesReused << ", \"pieces_culled\": " << f.piecesCulled
          << ", \"pieces_clipped\": " << f.piecesClipped << ", \"sample_test_efficiency\": " << eff;
        uint64_t rays = f.rays[0] + f.rays[1] + f.rays[2] + f.rays[3];
        if (rays > 0)
            o << ", \"rays\": {\"camera\": " << f.rays[0] << ", \"shadow\": " << f.rays[1]
              << ", \"reflection\": " << f.rays[2] << ", \"refraction\": " << f.rays[3]
              << "}, \"ray_geometries\": " << f.rayGeometries
              << ", \"ray_geometries_reused\": " << f.rayGeometriesReused
              << ", \"ray_triangles\": " << f.rayTriangles;
        o << "}";
        if (rays > 0)
            o << ", \"rays_per_second\": " << double(rays) / std::max(f.total, 1e-9)
              << ", \"ray_scene_s\": " << f.raySceneSeconds;
        o << ", \"effects\": {";
        bool first = true;
        auto sep = [&] {
            o << (first ? "" : ", ");
            first = false;
        };
        if (f.motionPrimitives > 0 || f.cameraMotion) {
            sep();
            o << "\"motion_blur\": {\"primitives\": " << f.motionPrimitives
              << ", \"camera\": " << (f.cameraMotion ? "true" : "false") << "}";
        }
        if (f.depthOfField) {
            sep();
            o << "\"depth_of_field\": true";
        }
        if (f.raytraced) {
            sep();
            o << "\"ray_traced\": true";
        }
        if (f.rays[1] > 0) {
            sep();
            o << "\"shadow_rays\": true";
        }
        if (f.rays[2] + f.rays[3] > 0) {
            sep();
            o << "\"traced_reflections\": true";
        }
        if (f.shadowMaps > 0 || f.reflectionMaps > 0) {
            sep();
            o << "\"maps\": {\"shadow\": " << f.shadowMaps
              << ", \"reflection\": " << f.reflectionMaps << "}";
        }
        o << "}";
        if (f.adaptive.targetVariance > 0) {
            const AdaptiveStats &a = f.adaptive;
            o << ", \"adaptive\": {\"target_variance\": " << a.targetVariance
              << ", \"samples_per_batch\": " << a.samplesPerBatch << ", \"pixels_by_samples\": {";
            bool any = false;
            for (size_t b = 0; b < a.pixelsByBatches.size(); ++b) {
                if (a.pixelsByBatches[b] == 0) continue;
                o << (any ? ", " : "") << "\"" << (b + 1) * uint64_t(a.samplesPerBatch)
                  << "\": " << a.pixelsByBatches[b];
                any = true;
            }
            o << "}, \"estimated_rmse\": " << a.estimatedRmse
              << ", \"estimated_max_error\": " << a.estimatedMaxError << "}";
        }
        o << ", \"lights\": [";
        for (size_t l = 0; l < f.lights.size(); ++l) {
            const LightStats &s = f.lights[l];
            o << (l ? ", " : "") << "{\"name\": " << jsonString(s.name) << ", \"maps\": " << s.maps
              << ", \"maps_reused\": " << s.mapsReused << ", \"map_time_s\": " << s.mapSeconds
              << ", \"lookups\": " << s.lookups << ", \"lookup_time_s\": " << s.lookupSeconds
              << "}";
        }
        o << "]";
        if (!f.nanPoints.empty()) {
            o << ", \"shaders\": [";
            for (size_t k = 0; k < f.nanPoints.size(); ++k)
                o << (k ? ", " : "") << "{\"name\": " << jsonString(f.nanPoints[k].first)
                  << ", \"nan_points_dropped\": " << f.nanPoints[k].second << "}";
            o << "]";
        }
        const MemoryStats &m = f.memory;
        o << ", \"memory_peak_bytes\": " << f.memoryPeakBytes
          << ", \"memory\": {\"peak\": " << f.memoryPeakBytes << ", \"at_start\": " << m.atStart
          << ", \"film\": " << m.film << ", \"samples\": " << m.samples
          << ", \"hiders\": " << m.hiders << ", \"grids\": " << m.grids
          << ", \"pieces\": " << m.pieces << ", \"shadow_maps\": " << m.shadowMaps
          << ", \"texture_cache\": " << m.textureCache << ", \"displays\": " << m.displays << "}}";
    }
    o << "]";
    if (sequence) {
        double frameSeconds = 0;
        for (const FrameStats &f : frames) frameSeconds += f.total;
        o << ", \"sequence\": {\"inputs\": " << sequence->inputs
          << ", \"frames_rendered\": " << frames.size() << ", \"frames_resumed\": [";
        for (size_t i = 0; i < sequence->resumed.size(); ++i)
            o << (i ? ", " : "") << sequence->resumed[i];
        o << "], \"frames_skipped\": " << sequence->skipped
          << ", \"wall_s\": " << sequence->wallSeconds
          << ", \"s_per_frame\": " << (frames.empty() ? 0.0 : frameSeconds / double(frames.size()))
          << ", \"memory_peak_bytes\": " << sequence->memoryPeakBytes << ", \"outputs\": {";
        for (size_t i = 0; i < sequence->outputs.size(); ++i) {
            o << (i ? ", " : "") << "\"" << sequence->outputs[i].first << "\": [";
            const std::vector<std::string> &names = sequence->outputs[i].second;
            for (size_t n = 0; n < names.size(); ++n) o << (n ? ", " : "") << jsonString(names[n]);
            o << "]";
        }
        o << "}}";
    }
    o << "}\n";
    return o.str();
}

}  // namespace penumbra
