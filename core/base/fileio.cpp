#include "core/base/fileio.h"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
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

namespace {

Status syncFile(const std::string& path) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0)
        return makeError(ErrorCode::Io,
                         path + ": cannot open to flush (" + std::strerror(errno) + ")");
    const bool ok = ::fsync(fd) == 0 || errno == EINVAL;  // EINVAL: a file system without fsync
    ::close(fd);
    if (!ok)
        return makeError(ErrorCode::Io,
                         path + ": cannot flush to disk (" + std::strerror(errno) + ")");
    return {};
}

void removeStaleTemps(const std::string& path) {
    namespace fs = std::filesystem;
    const fs::path target(path);
    const std::string prefix = target.filename().string() + ".tmp-";
    std::error_code ec;
    const fs::path dir = target.parent_path().empty() ? fs::path(".") : target.parent_path();
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
        const std::string name = it->path().filename().string();
        if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0)
            continue;
        // "<name>.tmp-<pid>" or a writer library's own "<name>.tmp-<pid>.XXXXXX".
        const std::string rest = name.substr(prefix.size());
        const size_t digits = rest.find_first_not_of("0123456789");
        if (digits == 0)
            continue;
        const long pid = std::strtol(rest.substr(0, digits).c_str(), nullptr, 10);
        if (pid <= 0 || pid == long(::getpid()))
            continue;
        if (::kill(pid_t(pid), 0) == 0 || errno != ESRCH)
            continue;  // its writer may still be running
        std::error_code removeError;
        fs::remove(it->path(), removeError);
    }
}

}  // namespace

std::string atomicTempPath(const std::string& path) {
    return path + ".tmp-" + std::to_string(::getpid());
}

Status commitAtomic(const std::string& tmp, const std::string& path) {
    if (Status s = syncFile(tmp); !s.ok()) {
        std::remove(tmp.c_str());
        return s;
    }
    if (std::rename(tmp.c_str(), path.c_str()) != 0) {
        const std::string why = std::strerror(errno);
        std::remove(tmp.c_str());
        return makeError(ErrorCode::Io, path + ": cannot replace file (" + why + ")");
    }
    // The rename itself is durable once the folder is flushed (best effort: some file systems
    // refuse to open or flush a folder).
    const std::filesystem::path dir = std::filesystem::path(path).parent_path();
    const int fd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd >= 0) {
        (void)::fsync(fd);
        ::close(fd);
    }
    removeStaleTemps(path);
    return {};
}

Status writeFileAtomic(const std::string& path, const void* data, size_t size) {
    const std::string tmp = atomicTempPath(path);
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
    return commitAtomic(tmp, path);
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
