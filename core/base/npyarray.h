#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "core/base/result.h"

namespace ls {

// Element types of the .npy files the project reads and writes.
enum class DType {
    Float32,
    Float64,
    Int8,
    Int16,
    Int32,
    Int64,
    UInt8,
    UInt16,
    UInt32,
    UInt64,
    Bool,
    Unicode
};

const char* dtypeName(DType type);
// Size in bytes of one element; for Unicode, of one UCS-4 character.
size_t dtypeSize(DType type);

// An n-dimensional array in memory: C order, native byte order. Numeric data live in `bytes`;
// Unicode string arrays (numpy '<U<n>') live in `strings` (UTF-8, one per element).
struct NpyArray {
    DType dtype = DType::Float32;
    std::vector<size_t> shape;
    std::vector<uint8_t> bytes;        // numeric elements, C order, native endian
    std::vector<std::string> strings;  // Unicode elements, C order
    size_t unicodeChars = 0;           // the <U n> width for Unicode arrays (0: computed on write)

    size_t elementCount() const;
    bool isNumeric() const { return dtype != DType::Unicode; }
    // "(12, 64, 184)"
    std::string shapeString() const;

    static NpyArray fromFloats(std::vector<size_t> shape, const std::vector<float>& values);
    static NpyArray fromDoubles(std::vector<size_t> shape, const std::vector<double>& values);
    static NpyArray fromInt64s(std::vector<size_t> shape, const std::vector<int64_t>& values);
    static NpyArray fromStrings(std::vector<size_t> shape, std::vector<std::string> values);

    // Converts any numeric dtype to float32 / float64 / int64; fails for Unicode.
    Result<std::vector<float>> toFloats() const;
    Result<std::vector<double>> toDoubles() const;
    Result<std::vector<int64_t>> toInt64s() const;
};

// Limits that protect against headers lying about the size.
struct NpyLimits {
    size_t maxHeaderBytes = 1 << 20;
    size_t maxDims = 8;
    uint64_t maxBytes = uint64_t(8) << 30;  // 8 GiB
};

// Parses a complete .npy file held in memory. `name` is used in error messages (a path, or
// "archive.npz:member"). Fails with Format for bad magic, a truncated file, a malformed header
// or a payload whose size disagrees with the header; Unsupported for dtypes outside DType
// (object arrays, structured dtypes, complex); Shape for too many dims or a huge shape.
Result<NpyArray> parseNpy(const uint8_t* data, size_t size, const std::string& name,
                          const NpyLimits& limits = {});
Result<NpyArray> readNpy(const std::string& path, const NpyLimits& limits = {});

// Serialises to .npy format version 1.0 (2.0 when the header needs it), little endian, C order.
std::vector<uint8_t> serializeNpy(const NpyArray& array);
// Writes atomically (temporary file + rename).
Status writeNpy(const std::string& path, const NpyArray& array);

}  // namespace ls
