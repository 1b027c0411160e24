#include "render/sat/ScreenSat.h"

#include <vector>

#include "render/ShaderBindings.h"

namespace obscura {
namespace {

constexpr GLuint COLUMN_GROUP = 64;  // local_size_x of sat_scan_columns.comp

GlTexture integerTexture(GLenum format, int width, int height) {
    GlTexture texture = createTexture(GL_TEXTURE_2D);
    glTextureStorage2D(texture.id(), 1, format, width, height);
    glTextureParameteri(texture.id(), GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTextureParameteri(texture.id(), GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    return texture;
}

}  // namespace

Result<std::shared_ptr<ScreenSat>> ScreenSat::create(int width, int height) {
    auto result = std::make_shared<ScreenSat>();
    result->mWidth = width;
    result->mHeight = height;
    if (Status s = result->mColor.resize(width, height); !s) return s.error();
    result->mSat = integerTexture(GL_RG32UI, width, height);
    result->mRayDepth = integerTexture(GL_R32UI, width, height);
    result->mBytes =
        static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * (4 + 8 + 4);
    return result;
}

Status ScreenSat::build(ProgramCache& programs, ScanSchedule schedule, int firstRow, int rowCount) {
    if (rowCount <= 0 || firstRow < 0 || firstRow + rowCount > mHeight) {
        firstRow = 0;
        rowCount = mHeight;
    }
    const bool sequential = resolveSchedule(schedule) == ScanSchedule::Sequential;
    std::vector<ShaderDefine> rowDefines;
    if (sequential) rowDefines.push_back({"SAT_SEQUENTIAL_ROWS", "1"});
    auto rows = programs.get({{GL_COMPUTE_SHADER, "sat_scan_rows.comp"}}, rowDefines);
    if (!rows) return rows.error();
    auto columns = programs.get({{GL_COMPUTE_SHADER, "sat_scan_columns.comp"}});
    if (!columns) return columns.error();

    // The ray cast wrote the image in a fragment shader.
    glMemoryBarrier(GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
    glBindImageTexture(IMAGE_VOM_SAT, mSat.id(), 0, GL_FALSE, 0, GL_READ_WRITE, GL_RG32UI);
    (*rows)->use();
    (*rows)->set("uLength", mWidth);
    (*rows)->set("uFirstRow", firstRow);
    if (sequential) {
        (*rows)->set("uRows", rowCount);
        glDispatchCompute((static_cast<GLuint>(rowCount) + COLUMN_GROUP - 1) / COLUMN_GROUP, 1, 1);
    } else {
        glDispatchCompute(static_cast<GLuint>(rowCount), 1, 1);
    }
    glMemoryBarrier(GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
    (*columns)->use();
    (*columns)->set("uDims", glm::ivec3(mWidth, firstRow + rowCount, 1));
    (*columns)->set("uFirstRow", firstRow);
    (*columns)->set("uAxis", 1);
    glDispatchCompute((static_cast<GLuint>(mWidth) + COLUMN_GROUP - 1) / COLUMN_GROUP, 1, 1);
    glMemoryBarrier(GL_TEXTURE_FETCH_BARRIER_BIT | GL_SHADER_IMAGE_ACCESS_BARRIER_BIT);
    glBindImageTexture(IMAGE_VOM_SAT, 0, 0, GL_FALSE, 0, GL_READ_WRITE, GL_RG32UI);
    glUseProgram(0);
    return {};
}

}  // namespace obscura
