#include "core/base/npz.h"

#include <cstdio>
#include <memory>

#include <zip.h>

#include "core/base/fileio.h"

namespace ls {

namespace {

struct ZipCloser {
    void operator()(zip_t* z) const { zip_discard(z); }
};
struct ZipFileCloser {
    void operator()(zip_file_t* f) const { zip_fclose(f); }
};

std::string memberName(const std::string& entry) {
    const std::string suffix = ".npy";
    if (entry.size() >= suffix.size() &&
        entry.compare(entry.size() - suffix.size(), suffix.size(), suffix) == 0)
        return entry.substr(0, entry.size() - suffix.size());
    return entry;
}

Result<NpzArchive> readArchive(zip_t* archive, const std::string& name, const NpyLimits& limits) {
    NpzArchive arrays;
    const zip_int64_t entries = zip_get_num_entries(archive, 0);
    for (zip_int64_t i = 0; i < entries; ++i) {
        zip_stat_t st;
        zip_stat_init(&st);
        if (zip_stat_index(archive, zip_uint64_t(i), 0, &st) != 0 || !(st.valid & ZIP_STAT_NAME) ||
            !(st.valid & ZIP_STAT_SIZE))
            return makeError(ErrorCode::Format,
                             name + ": entry " + std::to_string(i) + ": unreadable");
        const std::string entry = st.name;
        const std::string where = name + ":" + entry;
        if (!entry.empty() && entry.back() == '/')
            continue;  // a directory entry
        if (st.size > limits.maxBytes)
            return makeError(ErrorCode::Shape, where + ": uncompressed size " +
                                                   std::to_string(st.size) + " exceeds the limit");
        std::unique_ptr<zip_file_t, ZipFileCloser> file(
            zip_fopen_index(archive, zip_uint64_t(i), 0));
        if (!file)
            return makeError(ErrorCode::Format,
                             where + ": cannot open member (" + zip_strerror(archive) + ")");
        std::vector<uint8_t> bytes(size_t(st.size));
        zip_uint64_t got = 0;
        while (got < st.size) {
            const zip_int64_t n = zip_fread(file.get(), bytes.data() + got, st.size - got);
            if (n <= 0)
                break;
            got += zip_uint64_t(n);
        }
        if (got != st.size)
            return makeError(ErrorCode::Format, where + ": truncated or corrupt member (read " +
                                                    std::to_string(got) + " of " +
                                                    std::to_string(st.size) + " bytes)");
        LS_ASSIGN_OR_RETURN(NpyArray array, parseNpy(bytes.data(), bytes.size(), where, limits));
        arrays[memberName(entry)] = std::move(array);
    }
    return arrays;
}

Error openError(const std::string& name, zip_error_t* error) {
    const int code = zip_error_code_zip(error);
    const std::string why = zip_error_strerror(error);
    const ErrorCode ec = code == ZIP_ER_OPEN || code == ZIP_ER_READ || code == ZIP_ER_NOENT
                             ? ErrorCode::Io
                             : ErrorCode::Format;
    return makeError(ec, name + ": not a readable .npz archive (" + why + ")");
}

}  // namespace

Result<NpzArchive> readNpz(const std::string& path, const NpyLimits& limits) {
    int code = 0;
    std::unique_ptr<zip_t, ZipCloser> archive(
        zip_open(path.c_str(), ZIP_RDONLY | ZIP_CHECKCONS, &code));
    if (!archive) {
        zip_error_t error;
        zip_error_init_with_code(&error, code);
        Error e = openError(path, &error);
        zip_error_fini(&error);
        return e;
    }
    return readArchive(archive.get(), path, limits);
}

Result<NpzArchive> parseNpz(const uint8_t* data, size_t size, const std::string& name,
                            const NpyLimits& limits) {
    zip_error_t error;
    zip_error_init(&error);
    zip_source_t* source = zip_source_buffer_create(data, size, 0, &error);
    if (!source) {
        Error e = openError(name, &error);
        zip_error_fini(&error);
        return e;
    }
    std::unique_ptr<zip_t, ZipCloser> archive(
        zip_open_from_source(source, ZIP_RDONLY | ZIP_CHECKCONS, &error));
    if (!archive) {
        zip_source_free(source);
        Error e = openError(name, &error);
        zip_error_fini(&error);
        return e;
    }
    zip_error_fini(&error);
    return readArchive(archive.get(), name, limits);
}

Status writeNpz(const std::string& path, const NpzArchive& arrays) {
    const std::string tmp = atomicTempPath(path);
    int code = 0;
    zip_t* archive = zip_open(tmp.c_str(), ZIP_CREATE | ZIP_TRUNCATE, &code);
    if (!archive)
        return makeError(ErrorCode::Io, path + ": cannot create archive");
    // Buffers must outlive zip_close, which is when libzip reads them.
    std::vector<std::vector<uint8_t>> buffers;
    buffers.reserve(arrays.size());
    for (const auto& [name, array] : arrays) {
        buffers.push_back(serializeNpy(array));
        zip_source_t* source =
            zip_source_buffer(archive, buffers.back().data(), buffers.back().size(), 0);
        const zip_int64_t index = source ? zip_file_add(archive, (name + ".npy").c_str(), source,
                                                        ZIP_FL_OVERWRITE | ZIP_FL_ENC_UTF_8)
                                         : -1;
        if (index < 0) {
            if (source)
                zip_source_free(source);
            zip_discard(archive);
            std::remove(tmp.c_str());
            return makeError(ErrorCode::Io, path + ": cannot add member '" + name + "'");
        }
        zip_set_file_compression(archive, zip_uint64_t(index), ZIP_CM_DEFLATE, 6);
        // A fixed timestamp (1980-01-01) keeps the archive byte-identical across runs.
        zip_file_set_dostime(archive, zip_uint64_t(index), 0, 0x21, 0);
    }
    if (zip_close(archive) != 0) {
        const std::string why = zip_strerror(archive);
        zip_discard(archive);
        std::remove(tmp.c_str());
        return makeError(ErrorCode::Io, path + ": cannot write archive (" + why + ")");
    }
    return commitAtomic(tmp, path);
}

}  // namespace ls
