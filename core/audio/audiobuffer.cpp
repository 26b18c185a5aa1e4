#include "core/audio/audiobuffer.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>

#include "core/base/fileio.h"

namespace ls {

namespace {

constexpr uint16_t kFormatPcm = 0x0001;
constexpr uint16_t kFormatFloat = 0x0003;
constexpr uint16_t kFormatExtensible = 0xFFFE;
// Bytes 2..15 of every KSDATAFORMAT_SUBTYPE_* GUID; bytes 0..1 hold the format tag.
constexpr uint8_t kSubtypeGuidTail[14] = {0x00, 0x00, 0x00, 0x00, 0x10, 0x00, 0x80,
                                          0x00, 0x00, 0xAA, 0x00, 0x38, 0x9B, 0x71};

uint16_t readU16(const uint8_t* p) {
    return uint16_t(p[0] | (p[1] << 8));
}
uint32_t readU32(const uint8_t* p) {
    return uint32_t(p[0]) | (uint32_t(p[1]) << 8) | (uint32_t(p[2]) << 16) | (uint32_t(p[3]) << 24);
}

std::string fourcc(const uint8_t* p) {
    std::string s;
    for (int i = 0; i < 4; ++i) {
        const char c = char(p[i]);
        if (c >= 32 && c < 127) {
            s += c;
        } else {
            char buf[8];
            std::snprintf(buf, sizeof buf, "\\x%02x", unsigned(p[i]));
            s += buf;
        }
    }
    return s;
}

struct WavFormat {
    uint16_t tag = 0;  // PCM or float after resolving WAVE_FORMAT_EXTENSIBLE
    int channels = 0;
    int sampleRate = 0;
    int blockAlign = 0;
    int bitsPerSample = 0;
};

Error formatError(const std::string& name, const std::string& what) {
    return makeError(ErrorCode::Format, name + ": " + what);
}

Result<WavFormat> parseFmt(const uint8_t* p, uint32_t size, const std::string& name) {
    if (size < 16) {
        return formatError(
            name, "chunk 'fmt ': expected at least 16 bytes, found " + std::to_string(size));
    }
    WavFormat f;
    f.tag = readU16(p);
    f.channels = readU16(p + 2);
    f.sampleRate = int(std::min<uint32_t>(readU32(p + 4), 0x7FFFFFFF));
    f.blockAlign = readU16(p + 12);
    f.bitsPerSample = readU16(p + 14);
    if (f.tag == kFormatExtensible) {
        if (size < 40) {
            return formatError(name, "chunk 'fmt ': WAVE_FORMAT_EXTENSIBLE needs 40 bytes, found " +
                                         std::to_string(size));
        }
        const uint8_t* guid = p + 24;
        if (std::memcmp(guid + 2, kSubtypeGuidTail, sizeof kSubtypeGuidTail) != 0) {
            return makeError(ErrorCode::Unsupported,
                             name +
                                 ": chunk 'fmt ': WAVE_FORMAT_EXTENSIBLE sub-format GUID is "
                                 "not a standard KSDATAFORMAT_SUBTYPE");
        }
        f.tag = readU16(guid);
    }
    if (f.tag != kFormatPcm && f.tag != kFormatFloat) {
        char buf[16];
        std::snprintf(buf, sizeof buf, "0x%04x", unsigned(f.tag));
        return makeError(ErrorCode::Unsupported,
                         name +
                             ": chunk 'fmt ': format tag: expected PCM (0x0001) or IEEE "
                             "float (0x0003), found " +
                             buf);
    }
    if (f.channels == 0) {
        return formatError(name, "chunk 'fmt ': channels: expected >= 1, found 0");
    }
    if (f.sampleRate <= 0) {
        return formatError(name, "chunk 'fmt ': sample rate: expected > 0, found 0");
    }
    const bool pcmOk = f.tag == kFormatPcm && (f.bitsPerSample == 8 || f.bitsPerSample == 16 ||
                                               f.bitsPerSample == 24 || f.bitsPerSample == 32);
    const bool floatOk = f.tag == kFormatFloat && (f.bitsPerSample == 32 || f.bitsPerSample == 64);
    if (!pcmOk && !floatOk) {
        return makeError(
            ErrorCode::Unsupported,
            name + ": chunk 'fmt ': bits per sample: expected " +
                (f.tag == kFormatPcm ? "8, 16, 24 or 32 for PCM" : "32 or 64 for IEEE float") +
                ", found " + std::to_string(f.bitsPerSample));
    }
    const int expectedAlign = f.channels * (f.bitsPerSample / 8);
    if (f.blockAlign != expectedAlign) {
        return formatError(name, "chunk 'fmt ': block align: expected " +
                                     std::to_string(expectedAlign) + " (" +
                                     std::to_string(f.channels) + " channels x " +
                                     std::to_string(f.bitsPerSample) + " bits), found " +
                                     std::to_string(f.blockAlign));
    }
    return f;
}

inline float decodeSample(const uint8_t* p, const WavFormat& f) {
    if (f.tag == kFormatFloat) {
        if (f.bitsPerSample == 32) {
            float v;
            uint32_t u = readU32(p);
            std::memcpy(&v, &u, 4);
            return v;
        }
        uint64_t u = uint64_t(readU32(p)) | (uint64_t(readU32(p + 4)) << 32);
        double v;
        std::memcpy(&v, &u, 8);
        return float(v);
    }
    switch (f.bitsPerSample) {
        case 8:
            return (float(p[0]) - 128.0f) / 128.0f;
        case 16:
            return float(int16_t(readU16(p))) / 32768.0f;
        case 24: {
            int32_t v = int32_t(uint32_t(p[0]) | (uint32_t(p[1]) << 8) | (uint32_t(p[2]) << 16));
            if (v & 0x800000)
                v -= 0x1000000;
            return float(v) / 8388608.0f;
        }
        default:
            return float(double(int32_t(readU32(p))) / 2147483648.0);
    }
}

double besselI0(double x) {
    double sum = 1.0, term = 1.0;
    const double q = x * x / 4.0;
    for (int k = 1; k < 64; ++k) {
        term *= q / (double(k) * k);
        sum += term;
        if (term < sum * 1e-17)
            break;
    }
    return sum;
}

}  // namespace

Result<AudioBuffer> parseWav(const uint8_t* data, size_t size, const std::string& name) {
    if (size < 12) {
        return formatError(name, "truncated file: expected a 12-byte RIFF header, found " +
                                     std::to_string(size) + " bytes");
    }
    if (std::memcmp(data, "RIFF", 4) != 0) {
        return formatError(name, "bad magic: expected 'RIFF', found '" + fourcc(data) + "'");
    }
    if (std::memcmp(data + 8, "WAVE", 4) != 0) {
        return formatError(name,
                           "bad form type: expected 'WAVE', found '" + fourcc(data + 8) + "'");
    }
    // Streaming writers leave the RIFF size at 0 or 0xFFFFFFFF; otherwise it must fit the file.
    const uint32_t riffSize = readU32(data + 4);
    size_t end = size;
    if (riffSize != 0 && riffSize != 0xFFFFFFFFu) {
        if (uint64_t(riffSize) + 8 > size) {
            return formatError(name, "truncated file: RIFF header declares " +
                                         std::to_string(uint64_t(riffSize) + 8) +
                                         " bytes, file has " + std::to_string(size));
        }
        end = size_t(riffSize) + 8;
    }

    bool haveFmt = false;
    WavFormat fmt;
    const uint8_t* pcm = nullptr;
    size_t pcmBytes = 0;
    size_t pos = 12;
    while (pos + 8 <= end) {
        const uint8_t* chunk = data + pos;
        const std::string id = fourcc(chunk);
        uint64_t chunkSize = readU32(chunk + 4);
        const size_t remaining = end - pos - 8;
        const bool isData = std::memcmp(chunk, "data", 4) == 0;
        if (isData && (chunkSize == 0xFFFFFFFFu || (chunkSize == 0 && riffSize == 0xFFFFFFFFu))) {
            chunkSize = remaining;  // streamed: data runs to the end of the file
        }
        if (chunkSize > remaining) {
            return formatError(name, "chunk '" + id + "' at offset " + std::to_string(pos) +
                                         ": declares " + std::to_string(chunkSize) +
                                         " bytes, only " + std::to_string(remaining) +
                                         " remain (truncated file or lying chunk size)");
        }
        if (std::memcmp(chunk, "fmt ", 4) == 0) {
            if (haveFmt)
                return formatError(name, "more than one 'fmt ' chunk");
            LS_ASSIGN_OR_RETURN(fmt, parseFmt(chunk + 8, uint32_t(chunkSize), name));
            haveFmt = true;
        } else if (isData) {
            if (!haveFmt)
                return formatError(name, "chunk 'data' comes before chunk 'fmt '");
            pcm = chunk + 8;
            pcmBytes = size_t(chunkSize);
            break;  // everything after the samples is metadata we do not need
        }
        pos += 8 + size_t(chunkSize) + (chunkSize & 1);  // chunks are padded to even sizes
    }
    if (!haveFmt)
        return formatError(name, "missing chunk 'fmt '");
    if (pcm == nullptr)
        return formatError(name, "missing chunk 'data'");
    if (pcmBytes % size_t(fmt.blockAlign) != 0) {
        return formatError(name, "chunk 'data': size " + std::to_string(pcmBytes) +
                                     " is not a multiple of the block align " +
                                     std::to_string(fmt.blockAlign) + " (truncated file?)");
    }

    AudioBuffer out;
    out.sampleRate = fmt.sampleRate;
    const size_t frames = pcmBytes / size_t(fmt.blockAlign);
    const int bytesPerSample = fmt.bitsPerSample / 8;
    out.samples.resize(frames);
    const float scale = 1.0f / float(fmt.channels);
    for (size_t i = 0; i < frames; ++i) {
        const uint8_t* frame = pcm + i * size_t(fmt.blockAlign);
        float sum = 0.0f;
        for (int c = 0; c < fmt.channels; ++c)
            sum += decodeSample(frame + c * bytesPerSample, fmt);
        out.samples[i] = fmt.channels == 1 ? sum : sum * scale;
    }
    return out;
}

Result<AudioBuffer> readWav(const std::string& path) {
    LS_ASSIGN_OR_RETURN(std::vector<uint8_t> bytes, readFileBytes(path));
    return parseWav(bytes.data(), bytes.size(), path);
}

Status writeWav(const std::string& path, const AudioBuffer& audio) {
    if (audio.sampleRate <= 0) {
        return makeError(ErrorCode::InvalidArgument, path + ": sample rate: expected > 0, found " +
                                                         std::to_string(audio.sampleRate));
    }
    const uint64_t dataBytes = uint64_t(audio.samples.size()) * 2;
    if (dataBytes + 36 > 0xFFFFFFFFull) {
        return makeError(ErrorCode::InvalidArgument,
                         path + ": " + std::to_string(audio.samples.size()) +
                             " samples do not fit a RIFF file (4 GiB limit)");
    }
    std::vector<uint8_t> out(44 + size_t(dataBytes));
    auto put16 = [&](size_t at, uint16_t v) {
        out[at] = uint8_t(v);
        out[at + 1] = uint8_t(v >> 8);
    };
    auto put32 = [&](size_t at, uint32_t v) {
        for (int i = 0; i < 4; ++i)
            out[at + i] = uint8_t(v >> (8 * i));
    };
    std::memcpy(out.data(), "RIFF", 4);
    put32(4, uint32_t(36 + dataBytes));
    std::memcpy(out.data() + 8, "WAVEfmt ", 8);
    put32(16, 16);
    put16(20, kFormatPcm);
    put16(22, 1);
    put32(24, uint32_t(audio.sampleRate));
    put32(28, uint32_t(audio.sampleRate) * 2);
    put16(32, 2);
    put16(34, 16);
    std::memcpy(out.data() + 36, "data", 4);
    put32(40, uint32_t(dataBytes));
    for (size_t i = 0; i < audio.samples.size(); ++i) {
        float s = audio.samples[i];
        if (!(s == s))
            s = 0.0f;  // NaN
        s = std::clamp(s, -1.0f, 1.0f);
        const long v = std::clamp(std::lround(double(s) * 32767.0), -32768L, 32767L);
        put16(44 + 2 * i, uint16_t(int16_t(v)));
    }
    return writeFileAtomic(path, out.data(), out.size());
}

AudioBuffer resampleAudio(const AudioBuffer& audio, int targetRate) {
    AudioBuffer out;
    out.sampleRate = targetRate;
    if (targetRate <= 0 || audio.sampleRate <= 0 || audio.samples.empty())
        return out;
    if (targetRate == audio.sampleRate) {
        out.samples = audio.samples;
        return out;
    }
    // Rational ratio up/down: output sample n sits at input position n * down / up.
    const int64_t g = std::gcd(int64_t(targetRate), int64_t(audio.sampleRate));
    const int64_t up = targetRate / g;
    const int64_t down = audio.sampleRate / g;
    const int64_t inCount = int64_t(audio.samples.size());
    const int64_t outCount = (inCount * up + down - 1) / down;

    // Kaiser-windowed sinc low-pass at 0.95 x the lower Nyquist, 16 zero crossings each side.
    constexpr double kZeroCrossings = 16.0;
    constexpr double kRolloff = 0.95;
    constexpr double kBeta = 8.6;
    const double cutoff =
        kRolloff * std::min(1.0, double(up) / double(down));  // cycles/2 per input sample
    const double halfWidth = kZeroCrossings / cutoff;         // in input samples
    const int radius = int(std::ceil(halfWidth));
    const int taps = 2 * radius + 1;
    const double i0Beta = besselI0(kBeta);
    auto kernel = [&](double x) {  // x: distance in input samples
        const double r = x / halfWidth;
        if (std::abs(r) >= 1.0)
            return 0.0;
        const double w = besselI0(kBeta * std::sqrt(1.0 - r * r)) / i0Beta;
        const double t = M_PI * cutoff * x;
        const double sinc = std::abs(t) < 1e-12 ? 1.0 : std::sin(t) / t;
        return cutoff * sinc * w;
    };

    // One filter per phase when the phase count is small (all common rate pairs); otherwise
    // evaluate the kernel per output sample.
    const bool tabulate = up <= 4096;
    std::vector<float> table;
    if (tabulate) {
        table.resize(size_t(up) * size_t(taps));
        for (int64_t ph = 0; ph < up; ++ph) {
            const double frac = double(ph) / double(up);
            for (int k = 0; k < taps; ++k) {
                table[size_t(ph) * taps + k] = float(kernel(double(k - radius) - frac));
            }
        }
    }
    out.samples.resize(size_t(outCount));
    const float* in = audio.samples.data();
    for (int64_t n = 0; n < outCount; ++n) {
        const int64_t num = n * down;
        const int64_t base = num / up;
        const int64_t ph = num % up;
        const int64_t first = base - radius;
        const int kLo = int(std::max<int64_t>(0, -first));
        const int kHi = int(std::min<int64_t>(taps, inCount - first));
        double acc = 0.0;
        if (tabulate) {
            const float* h = table.data() + size_t(ph) * taps;
            for (int k = kLo; k < kHi; ++k)
                acc += double(h[k]) * in[first + k];
        } else {
            const double frac = double(ph) / double(up);
            for (int k = kLo; k < kHi; ++k)
                acc += kernel(double(k - radius) - frac) * in[first + k];
        }
        out.samples[size_t(n)] = float(acc);
    }
    return out;
}

}  // namespace ls
