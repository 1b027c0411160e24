// obscura-genvolume: writes the synthetic volumes of the large-volume
// benchmarks (docs/large-volumes.md) as raw or NRRD, one slice in memory at
// a time. Deterministic: the same size, type and seed give the same bytes.
#include <cstdio>
#include <map>
#include <string>

#include <CLI/CLI.hpp>

#include "obscura/bricks/SyntheticVolume.h"

namespace {

struct Preset {
    glm::ivec3 dims;
    obscura::ScalarType type;
};

// The sizes issue 17 benchmarks.
const std::map<std::string, Preset>& presets() {
    static const std::map<std::string, Preset> p = {
        {"1.5g", {{1024, 1024, 768}, obscura::ScalarType::UInt16}},
        {"4g", {{2048, 2048, 1024}, obscura::ScalarType::UInt8}},
        {"16g", {{2048, 2048, 2048}, obscura::ScalarType::UInt16}},
    };
    return p;
}

}  // namespace

int main(int argc, char** argv) {
    using namespace obscura;
    CLI::App app{"obscura-genvolume: deterministic synthetic volumes of any size (raw or NRRD)"};
    std::string preset;
    std::vector<int> dims;
    std::string type = "uint16";
    std::string out;
    std::uint64_t seed = 1;
    app.add_option("--preset", preset,
                   "1.5g (1024x1024x768 uint16), 4g (2048x2048x1024 uint8), "
                   "16g (2048x2048x2048 uint16)");
    app.add_option("--dims", dims, "W H D (instead of a preset)")->expected(3);
    app.add_option("--type", type, "uint8 or uint16 (with --dims)")->capture_default_str();
    app.add_option("--seed", seed, "Noise seed")->capture_default_str();
    app.add_option("--out", out,
                   "Output: FILE.nrrd, or a directory for name_WxHxD_type.raw (the raw loader's "
                   "naming)")
        ->required();
    CLI11_PARSE(app, argc, argv);

    SyntheticVolumeSpec spec;
    spec.seed = seed;
    if (!preset.empty()) {
        auto it = presets().find(preset);
        if (it == presets().end()) {
            std::fprintf(stderr, "obscura-genvolume: unknown preset %s\n", preset.c_str());
            return 2;
        }
        spec.dims = it->second.dims;
        spec.type = it->second.type;
    } else if (dims.size() == 3) {
        spec.dims = {dims[0], dims[1], dims[2]};
        if (type != "uint8" && type != "uint16") {
            std::fprintf(stderr, "obscura-genvolume: --type uint8 or uint16\n");
            return 2;
        }
        spec.type = type == "uint8" ? ScalarType::UInt8 : ScalarType::UInt16;
    } else {
        std::fprintf(stderr, "obscura-genvolume: give --preset or --dims\n");
        return 2;
    }
    std::filesystem::path path = out;
    VolumeFileFormat format = VolumeFileFormat::Nrrd;
    if (path.extension() != ".nrrd") {
        format = VolumeFileFormat::Raw;
        const std::string name = "synthetic_" + std::to_string(spec.dims.x) + "x" +
                                 std::to_string(spec.dims.y) + "x" + std::to_string(spec.dims.z) +
                                 "_" + scalarTypeName(spec.type) + ".raw";
        path /= name;
    }
    int lastPercent = -1;
    auto status = writeSyntheticVolume(spec, path, format, [&](double f) {
        const int percent = static_cast<int>(f * 100.0);
        if (percent != lastPercent && percent % 10 == 0)
            std::fprintf(stderr, "obscura-genvolume: %d%%\n", percent);
        lastPercent = percent;
    });
    if (!status) {
        std::fprintf(stderr, "obscura-genvolume: %s\n", status.message().c_str());
        return 1;
    }
    std::printf("%s\n", path.c_str());
    return 0;
}
