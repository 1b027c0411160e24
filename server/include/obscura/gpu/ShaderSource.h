#pragma once
// Resolves #include in embedded GLSL and maps compiler logs back to files.
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "obscura/util/EmbeddedFile.h"
#include "obscura/util/Result.h"

namespace obscura {

struct ShaderDefine {
    std::string name;
    std::string value;
};

// A shader with its includes expanded. Each file gets a GLSL source-string
// number through `#line L N`, so compiler messages "N:L(..)" or "N(L)" can be
// mapped back to the file and line.
struct ExpandedShader {
    std::string source;
    std::vector<std::string> files;  // index = source-string number

    // Rewrites a compiler log so every "N:L" / "N(L)" prefix names the file.
    std::string annotateLog(std::string_view log) const;
};

// `name` is a path inside shaders/. The file must begin with a #version line;
// defines are inserted right after it. Includes are `#include "file.glsl"`,
// relative to shaders/, each expanded once (include guards are implicit).
Result<ExpandedShader> expandShader(std::span<const EmbeddedFile> files, std::string_view name,
                                    std::span<const ShaderDefine> defines = {});

}  // namespace obscura
