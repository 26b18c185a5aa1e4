#include "core/base/fileio.h"

#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

namespace ls {

Result<std::vector<uint8_t>> readFileBytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in)
        return makeError(ErrorCode::Io,
                         path + ": cannot open for reading (" + std::strerror(errno) + ")");
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec))
        return makeError(ErrorCode::Io, path + ": is a directory, expected a file");
    in.seekg(0, std::ios::end);
    const std::streamoff size = in.tellg();
    if (size < 0)
        return makeError(ErrorCode::Io, path + ": cannot determine file size");
    in.seekg(0, std::ios::beg);
    std::vector<uint8_t> bytes(static_cast<size_t>(size));
    if (size > 0 && !in.read(reinterpret_cast<char*>(bytes.data()), size))
        return makeError(ErrorCode::Io, path + ": read failed");
    return bytes;
}

Result<std::string> readFileText(const std::string& path) {
    LS_ASSIGN_OR_RETURN(std::vector<uint8_t> bytes, readFileBytes(path));
    return std::string(bytes.begin(), bytes.end());
}

Status writeFileAtomic(const std::string& path, const void* data, size_t size) {
    const std::string tmp = path + ".tmp-" + std::to_string(::getpid());
    {
        std::FILE* f = std::fopen(tmp.c_str(), "wb");
        if (!f)
            return makeError(ErrorCode::Io,
                             path + ": cannot open for writing (" + std::strerror(errno) + ")");
        const bool ok = (size == 0 || std::fwrite(data, 1, size, f) == size) && std::fflush(f) == 0;
        const bool closed = std::fclose(f) == 0;
        if (!ok || !closed) {
            std::remove(tmp.c_str());
            return makeError(ErrorCode::Io, path + ": write failed (disk full?)");
        }
    }
    if (std::rename(tmp.c_str(), path.c_str()) != 0) {
        const std::string why = std::strerror(errno);
        std::remove(tmp.c_str());
        return makeError(ErrorCode::Io, path + ": cannot replace file (" + why + ")");
    }
    return {};
}

Status writeFileAtomic(const std::string& path, const std::string& text) {
    return writeFileAtomic(path, text.data(), text.size());
}

Status makeDirectories(const std::string& path) {
    std::error_code ec;
    std::filesystem::create_directories(path, ec);
    if (ec)
        return makeError(ErrorCode::Io, path + ": cannot create directory (" + ec.message() + ")");
    return {};
}

}  // namespace ls
