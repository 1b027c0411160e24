#include "obscura/volume/LabelVolume.h"

#include "obscura/volume/VolumeLoader.h"

namespace obscura {
namespace {

std::string dimsText(glm::ivec3 d) {
    return std::to_string(d.x) + "x" + std::to_string(d.y) + "x" + std::to_string(d.z);
}

}  // namespace

Status checkLabelVolume(const Volume& labels, const Volume& volume) {
    if (labels.type != ScalarType::UInt8 && labels.type != ScalarType::UInt16) {
        return makeError(std::string("labels: voxel type ") + scalarTypeName(labels.type) +
                         " is not a label type (uint8 or uint16 ids)");
    }
    if (labels.dims != volume.dims) {
        return makeError("labels: dims " + dimsText(labels.dims) + " do not match the volume's " +
                         dimsText(volume.dims));
    }
    return {};
}

Result<std::shared_ptr<const Volume>> loadLabelVolume(const std::string& spec,
                                                      const Volume& volume) {
    auto labels = loadVolume(spec);
    if (!labels) return makeError("labels: " + labels.message());
    if (Status s = checkLabelVolume(*labels, volume); !s) return s.error();
    return std::make_shared<const Volume>(std::move(*labels));
}

}  // namespace obscura
