#include "renderer/ri/shapecache.h"

#include <set>

namespace penumbra {

bool ShapeCache::cacheable(const std::string &request) {
    static const std::set<std::string> names = {"Sphere",
                                                "Cylinder",
                                                "Cone",
                                                "Disk",
                                                "Paraboloid",
                                                "Hyperboloid",
                                                "Torus",
                                                "Polygon",
                                                "GeneralPolygon",
                                                "PointsPolygons",
                                                "PointsGeneralPolygons",
                                                "SubdivisionMesh"};
    return names.count(request) > 0;
}

}  // namespace penumbra
