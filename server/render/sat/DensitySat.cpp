#include "render/sat/DensitySat.h"

#include <chrono>
#include <cstdio>
#include <optional>
#include <vector>

#include "obscura/gpu/GlProgram.h"
#include "render/ShaderBindings.h"
#include "render/sat/DensitySatCpu.h"

namespace obscura {
namespace {

using Clock = std::chrono::steady_clock;

constexpr GLuint COLUMN_GROUP = 64;  // local_size_x of sat_scan_columns.comp

double msSince(Clock::time_point start) {
    return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

struct GpuScanPrograms {
    GlProgram rows;
    GlProgram columns;
    bool sequential = false;  // x pass: one thread per line
};

Result<GpuScanPrograms> compileGpuScan(ScanSchedule schedule, bool valueMap) {
    const ShaderDefine define3d[] = {{"SAT_3D", "1"}};
    const bool sequential = resolveSchedule(schedule) == ScanSchedule::Sequential;
    std::vector<ShaderDefine> rowDefines = {{"SAT_3D", "1"}};
    if (sequential) rowDefines.push_back({"SAT_SEQUENTIAL_ROWS", "1"});
    if (valueMap) rowDefines.push_back({"SAT_VALUE_MAP", "1"});
    auto rows = GlProgram::build({{GL_COMPUTE_SHADER, "sat_scan_rows.comp"}}, rowDefines);
    if (!rows) return rows.error();
    auto columns = GlProgram::build({{GL_COMPUTE_SHADER, "sat_scan_columns.comp"}}, define3d);
    if (!columns) return columns.error();
    return GpuScanPrograms{std::move(*rows), std::move(*columns), sequential};
}

// The three separable compute passes (paper section 5.4, SX, SY, SZ), each
// timed with glFinish around it (a once-per-volume build can afford it).
void scanOnGpu(const VolumeTexture& volume, GLuint table, float quantMax,
               const GpuScanPrograms& programs, const SatValueMap* valueMap,
               std::array<double, 4>& stepMs) {
    const GlProgram* rows = &programs.rows;
    const GlProgram* columns = &programs.columns;
    const bool sequential = programs.sequential;
    const glm::ivec3 d = volume.dims();

    auto start = Clock::now();
    glBindImageTexture(IMAGE_SAT, table, 0, GL_TRUE, 0, GL_READ_WRITE, GL_R32UI);
    // x: one workgroup per (y, z) line, reading the scalar texture.
    rows->use();
    rows->set("uLength", d.x);
    rows->set("uQuantMax", quantMax);
    glBindTextureUnit(BINDING_VOLUME, volume.texture().id());
    GlBuffer map;
    if (valueMap != nullptr) {
        map = createBuffer();
        glNamedBufferStorage(
            map.id(), static_cast<GLsizeiptr>(valueMap->values.size() * sizeof(std::uint32_t)),
            valueMap->values.data(), 0);
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, SSBO_SAT_VALUE_MAP, map.id());
    }
    if (sequential) {
        rows->set("uRows", d.y);
        glDispatchCompute((static_cast<GLuint>(d.y) + COLUMN_GROUP - 1) / COLUMN_GROUP,
                          static_cast<GLuint>(d.z), 1);
    } else {
        glDispatchCompute(static_cast<GLuint>(d.y), static_cast<GLuint>(d.z), 1);
    }
    glMemoryBarrier(GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
    glFinish();
    glBindBufferBase(GL_SHADER_STORAGE_BUFFER, SSBO_SAT_VALUE_MAP, 0);
    stepMs[0] = msSince(start);
    // y then z, in place, one thread per column.
    columns->use();
    columns->set("uDims", d);
    const GLuint groupsX = (static_cast<GLuint>(d.x) + COLUMN_GROUP - 1) / COLUMN_GROUP;
    for (int axis = 1; axis <= 2; ++axis) {
        start = Clock::now();
        columns->set("uAxis", axis);
        glDispatchCompute(groupsX, static_cast<GLuint>(axis == 1 ? d.z : d.y), 1);
        glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
        glFinish();
        stepMs[static_cast<std::size_t>(axis)] = msSince(start);
    }
    glBindImageTexture(IMAGE_SAT, 0, 0, GL_TRUE, 0, GL_READ_WRITE, GL_R32UI);
    glUseProgram(0);
    stepMs[3] = 0.0;
}

// On a CPU rasteriser every image access of a compute pass is a per-lane
// gather or scatter, and the three passes cost 5x the volume's load time;
// plain CPU threads do the same scans in cache order (docs/methods/dsat3d.md).
SatBuildPath resolvePath(SatBuildPath path) {
    if (path != SatBuildPath::Auto) return path;
    return resolveSchedule(ScanSchedule::Auto) == ScanSchedule::Sequential ? SatBuildPath::Cpu
                                                                           : SatBuildPath::Gpu;
}

}  // namespace

Result<std::shared_ptr<DensitySat>> DensitySat::build(const VolumeTexture& volume,
                                                      SatBuildPath path, ScanSchedule schedule,
                                                      const SatValueMap* valueMap) {
    path = resolvePath(path);
    const float scalarMax = volume.internalFormat() == GL_R8 ? 255.0f : 65535.0f;
    if (valueMap != nullptr) {
        // Every quantised value has an entry, and no entry exceeds the map's
        // 1: box sums of edges up to MAX_EXACT_EDGE then fit in 32 bits.
        if (valueMap->values.size() != static_cast<std::size_t>(scalarMax) + 1 ||
            !(valueMap->quantMax >= 1.0f && valueMap->quantMax <= 65535.0f))
            return makeError("DensitySat::build(): the value map does not fit the volume");
        for (std::uint32_t v : valueMap->values)
            if (static_cast<float>(v) > valueMap->quantMax)
                return makeError("DensitySat::build(): a value map entry exceeds its quantMax");
    }
    // Compiled before the clock starts: the build time is the scans'.
    std::optional<GpuScanPrograms> programs;
    if (path == SatBuildPath::Gpu) {
        auto compiled = compileGpuScan(schedule, valueMap != nullptr);
        if (!compiled) return compiled.error();
        programs.emplace(std::move(*compiled));
    }
    glFinish();
    const auto start = Clock::now();
    const glm::ivec3 d = volume.dims();
    auto result = std::make_shared<DensitySat>();
    result->mDims = d;
    result->mQuantMax = valueMap != nullptr ? valueMap->quantMax : scalarMax;
    result->mPath = path;
    result->mBytes = static_cast<std::size_t>(d.x) * static_cast<std::size_t>(d.y) *
                     static_cast<std::size_t>(d.z) * 4;
    auto allocate = [&result, d]() -> GLuint {
        result->mTexture = createTexture(GL_TEXTURE_3D);
        const GLuint id = result->mTexture.id();
        glTextureStorage3D(id, 1, GL_R32UI, d.x, d.y, d.z);
        // Integer textures are complete only with nearest filtering.
        glTextureParameteri(id, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
        glTextureParameteri(id, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
        return id;
    };
    if (programs) {
        scanOnGpu(volume, allocate(), scalarMax, *programs, valueMap, result->mStepMs);
    } else {
        const Status scanned = scanDensitySatOnCpu(
            volume, allocate, valueMap != nullptr ? &valueMap->values : nullptr, result->mStepMs);
        if (!scanned.ok()) return scanned.error();
    }
    glFinish();
    result->mBuildMs = msSince(start);
    return result;
}

}  // namespace obscura
