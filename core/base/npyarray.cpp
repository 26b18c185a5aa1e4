#include "core/base/npyarray.h"

#include <algorithm>
#include <cstring>
#include <limits>

#include "core/base/fileio.h"

namespace ls {

namespace {

constexpr char kMagic[] = "\x93NUMPY";
constexpr size_t kMagicSize = 6;

bool hostIsLittleEndian() {
    const uint16_t probe = 1;
    uint8_t first;
    std::memcpy(&first, &probe, 1);
    return first == 1;
}

void byteSwapInPlace(uint8_t* data, size_t count, size_t width) {
    if (width <= 1)
        return;
    for (size_t i = 0; i < count; ++i)
        std::reverse(data + i * width, data + (i + 1) * width);
}

// A tiny parser for the Python dict literal of a .npy header, e.g.
// {'descr': '<f4', 'fortran_order': False, 'shape': (3, 64), }
class HeaderParser {
public:
    HeaderParser(const std::string& text, const std::string& name) : m_text(text), m_name(name) {}

    Status parse(std::string& descr, bool& fortran, std::vector<uint64_t>& shape) {
        bool haveDescr = false, haveFortran = false, haveShape = false;
        skipSpace();
        if (!consume('{'))
            return fail("expected '{' at the start of the header dict");
        while (true) {
            skipSpace();
            if (consume('}'))
                break;
            std::string key;
            LS_TRY(parseString(key));
            skipSpace();
            if (!consume(':'))
                return fail("expected ':' after key '" + key + "'");
            skipSpace();
            if (key == "descr") {
                LS_TRY(parseString(descr));
                haveDescr = true;
            } else if (key == "fortran_order") {
                LS_TRY(parseBool(fortran));
                haveFortran = true;
            } else if (key == "shape") {
                LS_TRY(parseTuple(shape));
                haveShape = true;
            } else {
                return fail("unexpected key '" + key + "'");
            }
            skipSpace();
            if (consume(','))
                continue;
            skipSpace();
            if (consume('}'))
                break;
            return fail("expected ',' or '}' in the header dict");
        }
        if (!haveDescr)
            return fail("missing 'descr'");
        if (!haveFortran)
            return fail("missing 'fortran_order'");
        if (!haveShape)
            return fail("missing 'shape'");
        return {};
    }

private:
    Error fail(const std::string& what) const {
        return makeError(ErrorCode::Format, m_name + ": header: " + what);
    }
    void skipSpace() {
        while (m_pos < m_text.size() && std::isspace(static_cast<unsigned char>(m_text[m_pos])))
            ++m_pos;
    }
    bool consume(char c) {
        if (m_pos < m_text.size() && m_text[m_pos] == c) {
            ++m_pos;
            return true;
        }
        return false;
    }
    Status parseString(std::string& out) {
        if (m_pos >= m_text.size() || (m_text[m_pos] != '\'' && m_text[m_pos] != '"'))
            return fail("expected a quoted string");
        const char quote = m_text[m_pos++];
        const size_t end = m_text.find(quote, m_pos);
        if (end == std::string::npos)
            return fail("unterminated string");
        out = m_text.substr(m_pos, end - m_pos);
        m_pos = end + 1;
        return {};
    }
    Status parseBool(bool& out) {
        if (m_text.compare(m_pos, 4, "True") == 0) {
            out = true;
            m_pos += 4;
        } else if (m_text.compare(m_pos, 5, "False") == 0) {
            out = false;
            m_pos += 5;
        } else {
            return fail("expected True or False for 'fortran_order'");
        }
        return {};
    }
    Status parseTuple(std::vector<uint64_t>& out) {
        if (!consume('('))
            return fail("expected '(' for 'shape'");
        out.clear();
        while (true) {
            skipSpace();
            if (consume(')'))
                return {};
            if (m_pos >= m_text.size() || !std::isdigit(static_cast<unsigned char>(m_text[m_pos])))
                return fail("expected a non-negative integer in 'shape'");
            uint64_t v = 0;
            while (m_pos < m_text.size() &&
                   std::isdigit(static_cast<unsigned char>(m_text[m_pos]))) {
                const uint64_t digit = uint64_t(m_text[m_pos++] - '0');
                if (v > (std::numeric_limits<uint64_t>::max() - digit) / 10)
                    return fail("dimension in 'shape' overflows");
                v = v * 10 + digit;
            }
            out.push_back(v);
            if (out.size() > 64)
                return fail("too many dimensions in 'shape'");
            skipSpace();
            if (consume(','))
                continue;
            skipSpace();
            if (consume(')'))
                return {};
            return fail("expected ',' or ')' in 'shape'");
        }
    }

    const std::string& m_text;
    const std::string& m_name;
    size_t m_pos = 0;
};

struct DescrInfo {
    DType dtype;
    bool bigEndian;
    size_t itemSize;  // bytes per element (Unicode: 4 * chars)
    size_t unicodeChars;
};

Result<DescrInfo> parseDescr(const std::string& descr, const std::string& name) {
    auto unsupported = [&]() {
        return makeError(ErrorCode::Unsupported, name + ": header: unsupported dtype '" + descr +
                                                     "' (expected float32/64, int, uint, bool or "
                                                     "unicode strings)");
    };
    if (descr.size() < 2)
        return unsupported();
    const char order = descr[0];
    if (order != '<' && order != '>' && order != '|' && order != '=')
        return unsupported();
    const bool big = order == '>' || (order == '=' && !hostIsLittleEndian());
    const char kind = descr[1];
    const std::string digits = descr.substr(2);
    if (digits.empty() || digits.size() > 9 ||
        !std::all_of(digits.begin(), digits.end(),
                     [](char c) { return std::isdigit(static_cast<unsigned char>(c)); }))
        return unsupported();
    const size_t n = std::stoul(digits);
    DescrInfo info{DType::Float32, big, n, 0};
    switch (kind) {
        case 'f':
            if (n == 4)
                info.dtype = DType::Float32;
            else if (n == 8)
                info.dtype = DType::Float64;
            else
                return unsupported();
            break;
        case 'i':
            if (n == 1)
                info.dtype = DType::Int8;
            else if (n == 2)
                info.dtype = DType::Int16;
            else if (n == 4)
                info.dtype = DType::Int32;
            else if (n == 8)
                info.dtype = DType::Int64;
            else
                return unsupported();
            break;
        case 'u':
            if (n == 1)
                info.dtype = DType::UInt8;
            else if (n == 2)
                info.dtype = DType::UInt16;
            else if (n == 4)
                info.dtype = DType::UInt32;
            else if (n == 8)
                info.dtype = DType::UInt64;
            else
                return unsupported();
            break;
        case 'b':
            if (n != 1)
                return unsupported();
            info.dtype = DType::Bool;
            break;
        case 'U':
            if (n == 0 || n > (1u << 20))
                return unsupported();
            info.dtype = DType::Unicode;
            info.unicodeChars = n;
            info.itemSize = 4 * n;
            break;
        default:
            return unsupported();
    }
    return info;
}

void appendUtf8(std::string& out, uint32_t cp) {
    if (cp < 0x80) {
        out.push_back(char(cp));
    } else if (cp < 0x800) {
        out.push_back(char(0xC0 | (cp >> 6)));
        out.push_back(char(0x80 | (cp & 0x3F)));
    } else if (cp < 0x10000) {
        out.push_back(char(0xE0 | (cp >> 12)));
        out.push_back(char(0x80 | ((cp >> 6) & 0x3F)));
        out.push_back(char(0x80 | (cp & 0x3F)));
    } else if (cp <= 0x10FFFF) {
        out.push_back(char(0xF0 | (cp >> 18)));
        out.push_back(char(0x80 | ((cp >> 12) & 0x3F)));
        out.push_back(char(0x80 | ((cp >> 6) & 0x3F)));
        out.push_back(char(0x80 | (cp & 0x3F)));
    } else {
        out += "\xEF\xBF\xBD";  // U+FFFD for invalid code points
    }
}

std::vector<uint32_t> decodeUtf8(const std::string& s) {
    std::vector<uint32_t> cps;
    size_t i = 0;
    while (i < s.size()) {
        const unsigned char c = static_cast<unsigned char>(s[i]);
        const size_t extra = c < 0x80         ? 0
                             : (c >> 5) == 6  ? 1
                             : (c >> 4) == 14 ? 2
                             : (c >> 3) == 30 ? 3
                                              : 4;
        uint32_t cp = extra == 0   ? c
                      : extra == 1 ? (c & 0x1Fu)
                      : extra == 2 ? (c & 0x0Fu)
                                   : (c & 0x07u);
        bool valid = extra < 4 && i + extra < s.size();
        for (size_t k = 1; valid && k <= extra; ++k) {
            const unsigned char cc = static_cast<unsigned char>(s[i + k]);
            valid = (cc >> 6) == 2;
            cp = (cp << 6) | (cc & 0x3Fu);
        }
        if (!valid) {
            cps.push_back(0xFFFD);  // replacement character for malformed UTF-8
            ++i;
            continue;
        }
        cps.push_back(cp);
        i += extra + 1;
    }
    return cps;
}

// Converts element i of a numeric array to double.
double elementAsDouble(const NpyArray& a, size_t i) {
    const uint8_t* p = a.bytes.data() + i * dtypeSize(a.dtype);
    auto load = [p](auto tag) {
        decltype(tag) v;
        std::memcpy(&v, p, sizeof(v));
        return static_cast<double>(v);
    };
    switch (a.dtype) {
        case DType::Float32:
            return load(float{});
        case DType::Float64:
            return load(double{});
        case DType::Int8:
            return load(int8_t{});
        case DType::Int16:
            return load(int16_t{});
        case DType::Int32:
            return load(int32_t{});
        case DType::Int64:
            return load(int64_t{});
        case DType::UInt8:
            return load(uint8_t{});
        case DType::UInt16:
            return load(uint16_t{});
        case DType::UInt32:
            return load(uint32_t{});
        case DType::UInt64:
            return load(uint64_t{});
        case DType::Bool:
            return load(uint8_t{}) != 0 ? 1.0 : 0.0;
        case DType::Unicode:
            return 0.0;
    }
    return 0.0;
}

std::string descrFor(const NpyArray& a, size_t unicodeChars) {
    // Always little endian; serializeNpy swaps on big-endian hosts.
    const char little = '<';
    switch (a.dtype) {
        case DType::Float32:
            return std::string(1, little) + "f4";
        case DType::Float64:
            return std::string(1, little) + "f8";
        case DType::Int8:
            return "|i1";
        case DType::Int16:
            return std::string(1, little) + "i2";
        case DType::Int32:
            return std::string(1, little) + "i4";
        case DType::Int64:
            return std::string(1, little) + "i8";
        case DType::UInt8:
            return "|u1";
        case DType::UInt16:
            return std::string(1, little) + "u2";
        case DType::UInt32:
            return std::string(1, little) + "u4";
        case DType::UInt64:
            return std::string(1, little) + "u8";
        case DType::Bool:
            return "|b1";
        case DType::Unicode:
            return std::string(1, little) + "U" + std::to_string(unicodeChars);
    }
    return "";
}

template <typename T>
NpyArray fromValues(DType type, std::vector<size_t> shape, const std::vector<T>& values) {
    NpyArray a;
    a.dtype = type;
    a.shape = std::move(shape);
    a.bytes.resize(values.size() * sizeof(T));
    if (!values.empty())
        std::memcpy(a.bytes.data(), values.data(), a.bytes.size());
    return a;
}

template <typename T>
Result<std::vector<T>> convertAll(const NpyArray& a) {
    if (!a.isNumeric())
        return makeError(ErrorCode::Unsupported, "expected a numeric array, found unicode strings");
    const size_t n = a.elementCount();
    std::vector<T> out(n);
    for (size_t i = 0; i < n; ++i)
        out[i] = static_cast<T>(elementAsDouble(a, i));
    return out;
}

}  // namespace

const char* dtypeName(DType type) {
    switch (type) {
        case DType::Float32:
            return "float32";
        case DType::Float64:
            return "float64";
        case DType::Int8:
            return "int8";
        case DType::Int16:
            return "int16";
        case DType::Int32:
            return "int32";
        case DType::Int64:
            return "int64";
        case DType::UInt8:
            return "uint8";
        case DType::UInt16:
            return "uint16";
        case DType::UInt32:
            return "uint32";
        case DType::UInt64:
            return "uint64";
        case DType::Bool:
            return "bool";
        case DType::Unicode:
            return "unicode";
    }
    return "?";
}

size_t dtypeSize(DType type) {
    switch (type) {
        case DType::Float64:
        case DType::Int64:
        case DType::UInt64:
            return 8;
        case DType::Float32:
        case DType::Int32:
        case DType::UInt32:
        case DType::Unicode:
            return 4;
        case DType::Int16:
        case DType::UInt16:
            return 2;
        case DType::Int8:
        case DType::UInt8:
        case DType::Bool:
            return 1;
    }
    return 1;
}

size_t NpyArray::elementCount() const {
    size_t n = 1;
    for (size_t d : shape)
        n *= d;
    return n;
}

std::string NpyArray::shapeString() const {
    std::string s = "(";
    for (size_t i = 0; i < shape.size(); ++i) {
        if (i)
            s += ", ";
        s += std::to_string(shape[i]);
    }
    if (shape.size() == 1)
        s += ",";
    return s + ")";
}

NpyArray NpyArray::fromFloats(std::vector<size_t> shape, const std::vector<float>& values) {
    return fromValues(DType::Float32, std::move(shape), values);
}
NpyArray NpyArray::fromDoubles(std::vector<size_t> shape, const std::vector<double>& values) {
    return fromValues(DType::Float64, std::move(shape), values);
}
NpyArray NpyArray::fromInt64s(std::vector<size_t> shape, const std::vector<int64_t>& values) {
    return fromValues(DType::Int64, std::move(shape), values);
}
NpyArray NpyArray::fromStrings(std::vector<size_t> shape, std::vector<std::string> values) {
    NpyArray a;
    a.dtype = DType::Unicode;
    a.shape = std::move(shape);
    a.strings = std::move(values);
    return a;
}

Result<std::vector<float>> NpyArray::toFloats() const {
    return convertAll<float>(*this);
}
Result<std::vector<double>> NpyArray::toDoubles() const {
    return convertAll<double>(*this);
}
Result<std::vector<int64_t>> NpyArray::toInt64s() const {
    return convertAll<int64_t>(*this);
}

Result<NpyArray> parseNpy(const uint8_t* data, size_t size, const std::string& name,
                          const NpyLimits& limits) {
    if (size < kMagicSize + 2 || std::memcmp(data, kMagic, kMagicSize) != 0)
        return makeError(ErrorCode::Format,
                         name + ": not a .npy file (bad magic; expected \\x93NUMPY)");
    const uint8_t major = data[6];
    if (major < 1 || major > 3)
        return makeError(ErrorCode::Unsupported,
                         name + ": unsupported .npy format version " + std::to_string(major));
    const size_t lenBytes = major == 1 ? 2 : 4;
    const size_t prefix = kMagicSize + 2 + lenBytes;
    if (size < prefix)
        return makeError(ErrorCode::Format,
                         name + ": truncated (file ends inside the header length)");
    uint64_t headerLen = 0;
    for (size_t i = 0; i < lenBytes; ++i)
        headerLen |= uint64_t(data[8 + i]) << (8 * i);
    if (headerLen > limits.maxHeaderBytes)
        return makeError(ErrorCode::Format, name + ": header length " + std::to_string(headerLen) +
                                                " exceeds the limit of " +
                                                std::to_string(limits.maxHeaderBytes) + " bytes");
    if (size - prefix < headerLen)
        return makeError(ErrorCode::Format, name + ": truncated (file ends inside the header)");
    const std::string header(reinterpret_cast<const char*>(data + prefix), size_t(headerLen));

    std::string descr;
    bool fortran = false;
    std::vector<uint64_t> shape;
    LS_TRY(HeaderParser(header, name).parse(descr, fortran, shape));
    LS_ASSIGN_OR_RETURN(DescrInfo info, parseDescr(descr, name));

    if (shape.size() > limits.maxDims)
        return makeError(ErrorCode::Shape, name + ": header: " + std::to_string(shape.size()) +
                                               " dimensions, at most " +
                                               std::to_string(limits.maxDims) + " supported");
    uint64_t count = 1;
    for (uint64_t d : shape) {
        if (d != 0 && count > limits.maxBytes / d)
            return makeError(ErrorCode::Shape, name + ": header: shape too large");
        count *= d;
    }
    if (info.itemSize != 0 && count > limits.maxBytes / info.itemSize)
        return makeError(ErrorCode::Shape, name + ": header: data would exceed " +
                                               std::to_string(limits.maxBytes) + " bytes");
    const uint64_t payload = count * info.itemSize;
    const uint64_t available = size - prefix - headerLen;
    if (available != payload)
        return makeError(ErrorCode::Format,
                         name + ": header promises " + std::to_string(payload) +
                             " bytes of data, file has " + std::to_string(available) +
                             (available < payload ? " (truncated)" : " (trailing bytes)"));

    NpyArray array;
    array.dtype = info.dtype;
    array.shape.assign(shape.begin(), shape.end());
    const uint8_t* body = data + prefix + headerLen;
    const bool swap = info.bigEndian == hostIsLittleEndian();

    // Element order: C order directly, or a permutation from Fortran order.
    std::vector<size_t> order;
    if (fortran && shape.size() > 1 && count > 0) {
        order.resize(size_t(count));
        const size_t rank = shape.size();
        std::vector<size_t> idx(rank, 0);
        for (size_t c = 0; c < count; ++c) {
            size_t f = 0, stride = 1;
            for (size_t d = 0; d < rank; ++d) {
                f += idx[d] * stride;
                stride *= size_t(shape[d]);
            }
            order[c] = f;
            for (size_t d = rank; d-- > 0;) {
                if (++idx[d] < shape[d])
                    break;
                idx[d] = 0;
            }
        }
    }
    auto source = [&](size_t c) { return order.empty() ? c : order[c]; };

    if (info.dtype == DType::Unicode) {
        array.unicodeChars = info.unicodeChars;
        array.strings.resize(size_t(count));
        for (size_t c = 0; c < count; ++c) {
            const uint8_t* p = body + source(c) * info.itemSize;
            std::string s;
            for (size_t k = 0; k < info.unicodeChars; ++k) {
                uint8_t b[4];
                std::memcpy(b, p + 4 * k, 4);
                if (info.bigEndian)
                    std::reverse(b, b + 4);
                const uint32_t cp = uint32_t(b[0]) | uint32_t(b[1]) << 8 | uint32_t(b[2]) << 16 |
                                    uint32_t(b[3]) << 24;
                if (cp == 0)
                    break;
                appendUtf8(s, cp);
            }
            array.strings[c] = std::move(s);
        }
        return array;
    }

    array.bytes.resize(size_t(payload));
    if (order.empty()) {
        if (payload)
            std::memcpy(array.bytes.data(), body, size_t(payload));
    } else {
        for (size_t c = 0; c < count; ++c)
            std::memcpy(array.bytes.data() + c * info.itemSize, body + order[c] * info.itemSize,
                        info.itemSize);
    }
    if (swap)
        byteSwapInPlace(array.bytes.data(), size_t(count), info.itemSize);
    return array;
}

Result<NpyArray> readNpy(const std::string& path, const NpyLimits& limits) {
    LS_ASSIGN_OR_RETURN(std::vector<uint8_t> bytes, readFileBytes(path));
    return parseNpy(bytes.data(), bytes.size(), path, limits);
}

std::vector<uint8_t> serializeNpy(const NpyArray& array) {
    size_t chars = array.unicodeChars;
    std::vector<std::vector<uint32_t>> codepoints;
    if (array.dtype == DType::Unicode) {
        codepoints.reserve(array.strings.size());
        size_t longest = 1;
        for (const std::string& s : array.strings) {
            codepoints.push_back(decodeUtf8(s));
            longest = std::max(longest, codepoints.back().size());
        }
        chars = std::max(chars, longest);
    }
    std::string header = "{'descr': '" + descrFor(array, chars) +
                         "', 'fortran_order': False, 'shape': " + array.shapeString() + ", }";
    // Pad with spaces so that the data start is 64-byte aligned, ending with '\n'.
    size_t prefix = kMagicSize + 2 + 2;
    bool v2 = false;
    size_t total = prefix + header.size() + 1;
    if (total % 64)
        total += 64 - total % 64;
    if (total - prefix > 65535) {
        v2 = true;
        prefix = kMagicSize + 2 + 4;
        total = prefix + header.size() + 1;
        if (total % 64)
            total += 64 - total % 64;
    }
    header.append(total - prefix - header.size() - 1, ' ');
    header.push_back('\n');

    std::vector<uint8_t> out;
    const size_t itemSize = array.dtype == DType::Unicode ? 4 * chars : dtypeSize(array.dtype);
    const size_t count =
        array.dtype == DType::Unicode ? array.strings.size() : array.bytes.size() / itemSize;
    out.reserve(total + count * itemSize);
    out.insert(out.end(), kMagic, kMagic + kMagicSize);
    out.push_back(v2 ? 2 : 1);
    out.push_back(0);
    const uint32_t len = uint32_t(header.size());
    for (size_t i = 0; i < (v2 ? 4u : 2u); ++i)
        out.push_back(uint8_t(len >> (8 * i)));
    out.insert(out.end(), header.begin(), header.end());
    if (array.dtype == DType::Unicode) {
        for (const auto& cps : codepoints) {
            for (size_t k = 0; k < chars; ++k) {
                const uint32_t cp = k < cps.size() ? cps[k] : 0;
                for (int b = 0; b < 4; ++b)
                    out.push_back(uint8_t(cp >> (8 * b)));
            }
        }
    } else {
        const size_t start = out.size();
        out.insert(out.end(), array.bytes.begin(), array.bytes.end());
        if (!hostIsLittleEndian())
            byteSwapInPlace(out.data() + start, count, itemSize);
    }
    return out;
}

Status writeNpy(const std::string& path, const NpyArray& array) {
    const std::vector<uint8_t> bytes = serializeNpy(array);
    return writeFileAtomic(path, bytes.data(), bytes.size());
}

}  // namespace ls
