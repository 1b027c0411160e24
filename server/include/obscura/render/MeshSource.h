#pragma once
// Where scene meshes come from (docs/meshes.md): STL/OBJ files, procedural
// demo meshes ("demo:implant", "demo:plate"), and the checks every mesh
// instance passes before it reaches a scene (limits, a finite invertible
// affine transform, colour and opacity in range).
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>

#include <glm/glm.hpp>

#include "obscura/render/Scene.h"
#include "obscura/util/Result.h"

namespace obscura {

constexpr std::size_t MAX_MESH_TRIANGLES = 1'000'000;        // per mesh
constexpr std::size_t MAX_SCENE_MESH_TRIANGLES = 2'000'000;  // all meshes of a scene
constexpr std::size_t MAX_SCENE_MESHES = 16;
constexpr std::uintmax_t MAX_MESH_FILE_BYTES = std::uintmax_t{256} << 20;

// "demo:implant" (a screw-like cylinder along z with a head, unit length,
// centred) or "demo:plate" (a 1 x 1 x 0.05 slab in the xy plane, centred).
Result<std::shared_ptr<const TriangleMesh>> makeDemoMesh(std::string_view name);

// A demo name, or an .stl / .obj file (size and triangle limits checked).
Result<std::shared_ptr<const TriangleMesh>> loadMeshSource(const std::string& source);

// loadMeshSource() as an instance named `source` with `transform` (checked).
Result<MeshInstance> loadMeshInstance(const std::string& source, const glm::mat4& transform);

// A mesh a client names: a demo, or a file under `dataDir` (the server's
// data directory; empty: demos only), as resolveUnderRoot() checks it.
Result<MeshInstance> loadClientMesh(const std::filesystem::path& dataDir, const std::string& source,
                                    const glm::mat4& transform);

// A path from a client, resolved under `root` (the server's data
// directory): relative, without "..", naming an existing regular file.
Result<std::filesystem::path> resolveUnderRoot(const std::filesystem::path& root,
                                               const std::string& relative);

// Stable hash of the triangles (for cache keys).
std::uint64_t meshFingerprint(const TriangleMesh& mesh);

// Finite, affine (last row 0 0 0 1) and invertible.
Status validateMeshTransform(const glm::mat4& transform);
// Transform, colour, opacity, mesh present and within the triangle limit.
Status validateMeshInstance(const MeshInstance& instance);
// Every instance, plus the per-scene count and triangle limits.
Status validateSceneMeshes(const std::vector<MeshInstance>& meshes);

// "tx,ty,tz,scale" (translate after a uniform scale) or 16 numbers of a
// row-major 4x4 matrix; the empty string is the identity.
Result<glm::mat4> parseMeshTransform(std::string_view text);

// Hash of what the occlusion volume depends on: the meshes, their
// transforms and opacities (not their colours). 0 for no meshes.
std::uint64_t meshOcclusionHash(const std::vector<MeshInstance>& meshes);

}  // namespace obscura
