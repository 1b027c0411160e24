#pragma once
// A file compiled into the binary (shaders, presets, web assets).
#include <span>
#include <string_view>

namespace obscura {

struct EmbeddedFile {
    std::string_view path;  // relative to the embedded folder, '/' separated
    std::string_view contents;
};

// Looks a path up in a table produced by obscura_embed_files(); nullptr if absent.
inline const EmbeddedFile* findEmbeddedFile(std::span<const EmbeddedFile> files,
                                            std::string_view path) {
    for (const EmbeddedFile& file : files)
        if (file.path == path) return &file;
    return nullptr;
}

std::span<const EmbeddedFile> embeddedShaders();
std::span<const EmbeddedFile> embeddedPresets();

}  // namespace obscura
