#pragma once
// The declarations of the structures RenderContext builds for every method
// (and of the shared scratch buffers): methods list them in structures(),
// and RenderContext keys them from the same declarations (StructureKey).
#include "obscura/render/RenderMethod.h"

namespace obscura::core_structures {

const StructureDeclaration& scalarVolume();
const StructureDeclaration& transferFunctionTable();
const StructureDeclaration& referenceStepTransferFunctionTable();
const StructureDeclaration& brickMinMax();
const StructureDeclaration& occupancyGrid();
const StructureDeclaration& gradientVolume();
const StructureDeclaration& labelTexture();
const StructureDeclaration& meshVertices();
const StructureDeclaration& meshSurfaceBuffers();
const StructureDeclaration& passAccumulation();

}  // namespace obscura::core_structures
