#include "render/TransferFunctionTexture.h"

namespace obscura {

std::shared_ptr<TransferFunctionTexture> TransferFunctionTexture::build(const TransferFunction& tf,
                                                                        double stepRatio) {
    auto result = std::make_shared<TransferFunctionTexture>();
    result->mTable = tf.bake(TF_TABLE_SIZE, stepRatio);
    result->mTexture = createTexture(GL_TEXTURE_1D);
    const GLuint id = result->mTexture.id();
    glTextureStorage1D(id, 1, GL_RGBA32F, TF_TABLE_SIZE);
    glTextureSubImage1D(id, 0, 0, TF_TABLE_SIZE, GL_RGBA, GL_FLOAT, result->mTable.data());
    glTextureParameteri(id, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTextureParameteri(id, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTextureParameteri(id, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    return result;
}

}  // namespace obscura
