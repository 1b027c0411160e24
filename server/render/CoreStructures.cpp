#include "render/CoreStructures.h"

namespace obscura::core_structures {

const StructureDeclaration& scalarVolume() {
    static const StructureDeclaration d{"scalar volume", INVALIDATED_BY_VOLUME,
                                        "1 B/voxel (8-bit) or 2 B/voxel"};
    return d;
}

const StructureDeclaration& transferFunctionTable() {
    static const StructureDeclaration d{"transfer-function table",
                                        INVALIDATED_BY_TRANSFER_FUNCTION | INVALIDATED_BY_STEP,
                                        "64 KiB"};
    return d;
}

const StructureDeclaration& referenceStepTransferFunctionTable() {
    static const StructureDeclaration d{"transfer-function table (reference step)",
                                        INVALIDATED_BY_TRANSFER_FUNCTION, "64 KiB"};
    return d;
}

const StructureDeclaration& brickMinMax() {
    static const StructureDeclaration d{"brick min/max", INVALIDATED_BY_VOLUME,
                                        "8 B per 8^3 brick (host)"};
    return d;
}

const StructureDeclaration& occupancyGrid() {
    static const StructureDeclaration d{"occupancy grid",
                                        INVALIDATED_BY_VOLUME | INVALIDATED_BY_TRANSFER_FUNCTION,
                                        "1 B per 8^3 brick"};
    return d;
}

const StructureDeclaration& gradientVolume() {
    static const StructureDeclaration d{"gradient volume", INVALIDATED_BY_VOLUME,
                                        "4 B/voxel (8-bit) or 8 B/voxel"};
    return d;
}

const StructureDeclaration& labelTexture() {
    // Keyed by the labels' own id (labels are no flag of their own).
    static const StructureDeclaration d{"label ids", 0, "1 or 2 B/voxel of the labels"};
    return d;
}

const StructureDeclaration& meshVertices() {
    // Keyed by the mesh's own id.
    static const StructureDeclaration d{"mesh vertices", 0, "24 B/vertex"};
    return d;
}

const StructureDeclaration& meshSurfaceBuffers() {
    static const StructureDeclaration d{"mesh surface buffers", INVALIDATED_BY_VIEWPORT,
                                        "per pixel: colour and depth"};
    return d;
}

const StructureDeclaration& passAccumulation() {
    static const StructureDeclaration d{"pass accumulation", INVALIDATED_BY_VIEWPORT,
                                        "16 B/pixel (RGBA32F), only when a frame averages passes"};
    return d;
}

}  // namespace obscura::core_structures
