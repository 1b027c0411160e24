#include "render/reference/ExtinctionTable.h"

#include <algorithm>
#include <cmath>

#include "render/TransferFunctionTexture.h"

namespace obscura {

double opticalDepthPerReferenceStep(double alpha) {
    const double a = std::clamp(alpha, 0.0, 1.0);
    if (a >= 1.0) return OPAQUE_OPTICAL_DEPTH;
    return std::min(-std::log1p(-a), OPAQUE_OPTICAL_DEPTH);
}

std::shared_ptr<ExtinctionTable> ExtinctionTable::build(const TransferFunction& tf) {
    auto result = std::make_shared<ExtinctionTable>();
    // Step ratio 1: tau_a as defined, per reference step.
    const std::vector<glm::vec4> rgba = tf.bake(TF_TABLE_SIZE, 1.0);
    result->mTable.resize(rgba.size());
    for (std::size_t i = 0; i < rgba.size(); ++i)
        result->mTable[i] = static_cast<float>(opticalDepthPerReferenceStep(rgba[i].a));
    result->mTexture = createTexture(GL_TEXTURE_1D);
    const GLuint id = result->mTexture.id();
    const auto size = static_cast<GLsizei>(result->mTable.size());
    glTextureStorage1D(id, 1, GL_R32F, size);
    glTextureSubImage1D(id, 0, 0, size, GL_RED, GL_FLOAT, result->mTable.data());
    glTextureParameteri(id, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTextureParameteri(id, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTextureParameteri(id, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    return result;
}

}  // namespace obscura
