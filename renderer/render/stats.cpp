#include "renderer/render/stats.h"

#include <fstream>
#include <sstream>

namespace penumbra {

uint64_t peakResidentBytes() {
    std::ifstream in("/proc/self/status");
    for (std::string line; std::getline(in, line);)
        if (line.rfind("VmHWM:", 0) == 0) return std::stoull(line.substr(6)) * 1024;
    return 0;
}

std::string statsJson(const std::vector<FrameStats> &frames) {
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
          << ", \"sample_test_efficiency\": " << eff << "}, \"effects\": {";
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
        o << "}, \"lights\": [";
        for (size_t l = 0; l < f.lights.size(); ++l) {
            const LightStats &s = f.lights[l];
            o << (l ? ", " : "") << "{\"name\": \"" << s.name << "\", \"maps\": " << s.maps
              << ", \"maps_reused\": " << s.mapsReused << ", \"map_time_s\": " << s.mapSeconds
              << ", \"lookups\": " << s.lookups << ", \"lookup_time_s\": " << s.lookupSeconds
              << "}";
        }
        o << "], \"memory_peak_bytes\": " << f.memoryPeakBytes << "}";
    }
    o << "]}\n";
    return o.str();
}

}  // namespace penumbra
