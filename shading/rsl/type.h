// Shading-language types: a base type, an optional fixed array length, and whether the value is
// uniform (one per batch) or varying (one per point).
#pragma once

#include <string>

namespace penumbra::rsl {

enum class Base : unsigned char { Float, Color, Point, Vector, Normal, Matrix, String, Void };
enum class Storage : unsigned char { Default, Uniform, Varying };

struct Type {
    Base base = Base::Float;
    int arraySize = 0;  // 0: not an array
    Storage storage = Storage::Default;

    static Type voidType() { return {Base::Void}; }
    bool isTriple() const {
        return arraySize == 0 && (base == Base::Color || base == Base::Point ||
                                  base == Base::Vector || base == Base::Normal);
    }
    bool isPointLike() const {  // point, vector or normal: the geometric triples
        return arraySize == 0 &&
               (base == Base::Point || base == Base::Vector || base == Base::Normal);
    }
    bool isFloat() const { return base == Base::Float && arraySize == 0; }
    bool isString() const { return base == Base::String && arraySize == 0; }
    bool isMatrix() const { return base == Base::Matrix && arraySize == 0; }
    bool isArray() const { return arraySize > 0; }
    Type element() const { return {base, 0, storage}; }
    // Floats per element: 1, 3 or 16 (strings are one slot of a string table).
    int components() const {
        switch (base) {
            case Base::Color:
            case Base::Point:
            case Base::Vector:
            case Base::Normal:
                return 3;
            case Base::Matrix:
                return 16;
            case Base::Void:
                return 0;
            default:
                return 1;
        }
    }
    int slots() const { return components() * (arraySize > 0 ? arraySize : 1); }
    bool sameShape(const Type &o) const { return base == o.base && arraySize == o.arraySize; }
};

inline const char *baseName(Base b) {
    switch (b) {
        case Base::Float:
            return "float";
        case Base::Color:
            return "color";
        case Base::Point:
            return "point";
        case Base::Vector:
            return "vector";
        case Base::Normal:
            return "normal";
        case Base::Matrix:
            return "matrix";
        case Base::String:
            return "string";
        case Base::Void:
            return "void";
    }
    return "?";
}

inline std::string typeName(const Type &t) {
    std::string s = baseName(t.base);
    if (t.arraySize > 0) {
        s += '[';
        s += std::to_string(t.arraySize);
        s += ']';
    }
    return s;
}

}  // namespace penumbra::rsl
