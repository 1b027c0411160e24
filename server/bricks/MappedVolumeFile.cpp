#include "obscura/bricks/MappedVolumeFile.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <map>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <utility>

namespace obscura {
namespace {

constexpr std::size_t MAX_NRRD_HEADER = 64 * 1024;
constexpr int MAX_EDGE = 1 << 20;

std::string lower(std::string s) {
    for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

std::string trim(const std::string& s) {
    const auto first = s.find_first_not_of(" \t\r");
    if (first == std::string::npos) return {};
    return s.substr(first, s.find_last_not_of(" \t\r") - first + 1);
}

std::optional<ScalarType> typeNamed(const std::string& name) {
    static const std::map<std::string, ScalarType> names = {
        {"uchar", ScalarType::UInt8},
        {"unsigned char", ScalarType::UInt8},
        {"uint8", ScalarType::UInt8},
        {"uint8_t", ScalarType::UInt8},
        {"ushort", ScalarType::UInt16},
        {"unsigned short", ScalarType::UInt16},
        {"unsigned short int", ScalarType::UInt16},
        {"uint16", ScalarType::UInt16},
        {"uint16_t", ScalarType::UInt16},
        {"short", ScalarType::Int16},
        {"short int", ScalarType::Int16},
        {"signed short", ScalarType::Int16},
        {"int16", ScalarType::Int16},
        {"int16_t", ScalarType::Int16}};
    auto it = names.find(lower(name));
    if (it == names.end()) return std::nullopt;
    return it->second;
}

struct NrrdLayout {
    glm::ivec3 dims{0};
    ScalarType type = ScalarType::UInt8;
    std::uint64_t offset = 0;
};

Result<NrrdLayout> readNrrdHeader(int fd, const std::string& name) {
    std::string head(MAX_NRRD_HEADER, '\0');
    const ssize_t got = ::pread(fd, head.data(), head.size(), 0);
    if (got < 8) return makeError("MappedVolumeFile::open(): " + name + " is too short for NRRD");
    head.resize(static_cast<std::size_t>(got));
    if (!head.starts_with("NRRD000")) return makeError("MappedVolumeFile::open(): no NRRD magic");
    const auto end = head.find("\n\n");
    if (end == std::string::npos)
        return makeError("MappedVolumeFile::open(): no end of the NRRD header in 64 KiB");
    std::map<std::string, std::string> fields;
    std::istringstream lines(head.substr(0, end));
    std::string line;
    std::getline(lines, line);  // magic
    while (std::getline(lines, line)) {
        if (line.empty() || line[0] == '#') continue;
        const auto colon = line.find(':');
        if (colon == std::string::npos) continue;
        std::string value = line.substr(colon + 1);
        if (!value.empty() && value[0] == '=') continue;  // key/value pairs
        fields[lower(trim(line.substr(0, colon)))] = trim(value);
    }
    NrrdLayout layout;
    auto type = typeNamed(fields["type"]);
    if (!type)
        return makeError("MappedVolumeFile::open(): NRRD type '" + fields["type"] +
                         "' (supported: uint8, uint16, int16)");
    layout.type = *type;
    if (fields["dimension"] != "3")
        return makeError("MappedVolumeFile::open(): NRRD dimension must be 3");
    if (lower(fields["encoding"]) != "raw")
        return makeError(
            "MappedVolumeFile::open(): NRRD encoding must be raw (convert gzip first)");
    if (fields.count("data file") || fields.count("datafile"))
        return makeError("MappedVolumeFile::open(): detached NRRD data is not supported here");
    if (fields.count("byte skip") && fields["byte skip"] != "0")
        return makeError("MappedVolumeFile::open(): NRRD byte skip is not supported");
    if (layout.type != ScalarType::UInt8 && lower(fields["endian"]) != "little")
        return makeError("MappedVolumeFile::open(): only little-endian NRRD data");
    std::istringstream sizes(fields["sizes"]);
    long long s[3] = {0, 0, 0};
    if (!(sizes >> s[0] >> s[1] >> s[2]))
        return makeError("MappedVolumeFile::open(): NRRD sizes must be three integers");
    for (int i = 0; i < 3; ++i) {
        if (s[i] < 1 || s[i] > MAX_EDGE)
            return makeError("MappedVolumeFile::open(): NRRD size out of 1..2^20");
        layout.dims[i] = static_cast<int>(s[i]);
    }
    layout.offset = end + 2;
    return layout;
}

Result<std::pair<glm::ivec3, ScalarType>> layoutFromName(const std::string& name) {
    static const std::regex pattern(R"(.*_(\d+)x(\d+)x(\d+)_(uint8|uint16|int16)\.raw)",
                                    std::regex::icase);
    std::smatch m;
    if (!std::regex_match(name, m, pattern))
        return makeError("MappedVolumeFile::open(): " + name +
                         ": expected name_WxHxD_type.raw (uint8, uint16, int16)");
    glm::ivec3 dims;
    for (int i = 0; i < 3; ++i) {
        const std::string digits = m[i + 1].str();
        if (digits.size() > 7 || std::stoll(digits) < 1 || std::stoll(digits) > MAX_EDGE)
            return makeError("MappedVolumeFile::open(): size out of 1..2^20 in " + name);
        dims[i] = static_cast<int>(std::stoll(digits));
    }
    return std::make_pair(dims, *typeNamed(m[4].str()));
}

}  // namespace

MappedVolumeFile::~MappedVolumeFile() {
    reset();
}

MappedVolumeFile::MappedVolumeFile(MappedVolumeFile&& other) noexcept {
    *this = std::move(other);
}

MappedVolumeFile& MappedVolumeFile::operator=(MappedVolumeFile&& other) noexcept {
    if (this == &other) return *this;
    reset();
    mFd = std::exchange(other.mFd, -1);
    mMap = std::exchange(other.mMap, nullptr);
    mMapBytes = std::exchange(other.mMapBytes, 0);
    mOffset = other.mOffset;
    mDims = other.mDims;
    mType = other.mType;
    mSliceBytes = other.mSliceBytes;
    mFingerprint = other.mFingerprint;
    mBorrowed = std::exchange(other.mBorrowed, false);
    return *this;
}

void MappedVolumeFile::reset() {
    if (mMap != nullptr && !mBorrowed) ::munmap(mMap, mMapBytes);
    if (mFd >= 0) ::close(mFd);
    mMap = nullptr;
    mFd = -1;
    mBorrowed = false;
}

Result<MappedVolumeFile> MappedVolumeFile::open(const std::filesystem::path& path) {
    const std::string name = path.filename().string();
    if (lower(path.extension().string()) == ".nrrd") {
        const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
        if (fd < 0) return makeError("MappedVolumeFile::open(): cannot open " + path.string());
        auto layout = readNrrdHeader(fd, name);
        ::close(fd);
        if (!layout) return layout.error();
        return openRaw(path, layout->dims, layout->type, layout->offset);
    }
    auto layout = layoutFromName(name);
    if (!layout) return layout.error();
    return openRaw(path, layout->first, layout->second);
}

Result<MappedVolumeFile> MappedVolumeFile::openRaw(const std::filesystem::path& path,
                                                   glm::ivec3 dims, ScalarType type,
                                                   std::uint64_t offset) {
    if (type != ScalarType::UInt8 && type != ScalarType::UInt16 && type != ScalarType::Int16)
        return makeError("MappedVolumeFile::openRaw(): only uint8, uint16 and int16 volumes");
    for (int i = 0; i < 3; ++i)
        if (dims[i] < 1 || dims[i] > MAX_EDGE)
            return makeError("MappedVolumeFile::openRaw(): dims out of 1..2^20");
    MappedVolumeFile file;
    file.mFd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (file.mFd < 0) return makeError("MappedVolumeFile::openRaw(): cannot open " + path.string());
    struct stat st {};
    if (::fstat(file.mFd, &st) != 0 || !S_ISREG(st.st_mode))
        return makeError("MappedVolumeFile::openRaw(): " + path.string() + " is not a file");
    file.mDims = dims;
    file.mType = type;
    file.mSliceBytes =
        static_cast<std::size_t>(dims.x) * static_cast<std::size_t>(dims.y) * bytesPerVoxel(type);
    // 2^20 per edge and 2 B per voxel: at most 2^61 bytes, no overflow.
    const std::uint64_t need = offset + file.dataBytes();
    if (static_cast<std::uint64_t>(st.st_size) < need)
        return makeError("MappedVolumeFile::openRaw(): " + path.string() + " holds " +
                         std::to_string(st.st_size) + " bytes, the layout needs " +
                         std::to_string(need));
    file.mMapBytes = static_cast<std::size_t>(need);
    file.mMap = ::mmap(nullptr, file.mMapBytes, PROT_READ, MAP_SHARED, file.mFd, 0);
    if (file.mMap == MAP_FAILED) {
        file.mMap = nullptr;
        return makeError("MappedVolumeFile::openRaw(): mmap failed for " + path.string());
    }
    ::madvise(file.mMap, file.mMapBytes, MADV_SEQUENTIAL);
    file.mOffset = offset;
    const std::uint64_t mtime = static_cast<std::uint64_t>(st.st_mtim.tv_sec) * 1000000000ull +
                                static_cast<std::uint64_t>(st.st_mtim.tv_nsec);
    file.mFingerprint = (static_cast<std::uint64_t>(st.st_size) * 0x9e3779b97f4a7c15ull) ^ mtime;
    return file;
}

Result<MappedVolumeFile> MappedVolumeFile::view(const Volume& volume, std::uint64_t fingerprint) {
    const ScalarType type = volume.type;
    if (type != ScalarType::UInt8 && type != ScalarType::UInt16 && type != ScalarType::Int16)
        return makeError("MappedVolumeFile::view(): only uint8, uint16 and int16 volumes");
    const glm::ivec3 dims = volume.dims;
    for (int i = 0; i < 3; ++i)
        if (dims[i] < 1 || dims[i] > MAX_EDGE)
            return makeError("MappedVolumeFile::view(): dims out of 1..2^20");
    MappedVolumeFile file;
    file.mDims = dims;
    file.mType = type;
    file.mSliceBytes =
        static_cast<std::size_t>(dims.x) * static_cast<std::size_t>(dims.y) * bytesPerVoxel(type);
    if (volume.voxels.size() != file.dataBytes())
        return makeError("MappedVolumeFile::view(): the volume holds " +
                         std::to_string(volume.voxels.size()) + " bytes, its dims need " +
                         std::to_string(file.dataBytes()));
    // Read only, as a mapping is: the converter never writes its source.
    file.mMap = const_cast<std::byte*>(volume.voxels.data());
    file.mMapBytes = volume.voxels.size();
    file.mFingerprint = fingerprint;
    file.mBorrowed = true;
    return file;
}

const std::byte* MappedVolumeFile::slice(int z) const {
    return static_cast<const std::byte*>(mMap) + mOffset +
           static_cast<std::uint64_t>(z) * mSliceBytes;
}

void MappedVolumeFile::release(int zBegin, int zEnd) const {
    if (mBorrowed) return;
    zBegin = std::clamp(zBegin, 0, mDims.z);
    zEnd = std::clamp(zEnd, zBegin, mDims.z);
    const std::uintptr_t page = static_cast<std::uintptr_t>(::sysconf(_SC_PAGESIZE));
    auto begin = reinterpret_cast<std::uintptr_t>(slice(zBegin));
    const auto end = reinterpret_cast<std::uintptr_t>(slice(zEnd));
    begin = (begin + page - 1) / page * page;  // whole pages inside the range only
    if (end > begin)
        ::madvise(reinterpret_cast<void*>(begin), (end - begin) / page * page, MADV_DONTNEED);
}

}  // namespace obscura
