// obscura-pyramid: converts a raw/NRRD volume into the bricked, compressed
// multi-resolution cache file (docs/large-volumes.md) and prints the input
// throughput; --verify checks an existing file instead.
#include <sys/resource.h>

#include <cstdio>
#include <string>

#include <CLI/CLI.hpp>

#include "obscura/bricks/PyramidBuilder.h"
#include "obscura/bricks/PyramidFile.h"
#include "obscura/volume/VolumeLoader.h"

namespace {

double peakRssMb() {
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    return static_cast<double>(usage.ru_maxrss) / 1024.0;
}

int verify(const std::string& path) {
    auto file = obscura::PyramidFile::open(path, /*verifyBricks=*/true);
    if (!file) {
        std::fprintf(stderr, "obscura-pyramid: %s\n", file.message().c_str());
        return 1;
    }
    const auto& g = file->geometry();
    std::printf("%s: %dx%dx%d %s, %zu levels, %llu bricks of %d^3 (apron %d): intact\n",
                path.c_str(), g.dims.x, g.dims.y, g.dims.z, obscura::scalarTypeName(g.type),
                g.levels.size(), static_cast<unsigned long long>(g.brickCount()), g.brickSize,
                g.apron);
    return 0;
}

}  // namespace

int main(int argc, char** argv) {
    using namespace obscura;
    CLI::App app{"obscura-pyramid: streaming brick pyramid converter (raw/NRRD -> .obpyr)"};
    std::string input;
    std::string output;
    bool verifyOnly = false;
    PyramidBuildOptions options;
    app.add_option("input", input, "Volume: FILE.nrrd (raw encoding) or name_WxHxD_type.raw")
        ->required();
    app.add_option("output", output, "Pyramid file to write");
    app.add_flag("--verify", verifyOnly, "Check INPUT as a pyramid file instead");
    app.add_option("--level", options.compressionLevel, "zstd level")->capture_default_str();
    app.add_option("--threads", options.threads, "Workers")->capture_default_str();
    app.add_option("--brick", options.brickSize, "Brick edge, apron included")
        ->capture_default_str();
    app.add_option("--apron", options.apron, "Voxels of the neighbours each brick stores")
        ->capture_default_str()
        ->check(CLI::Range(0, 4));
    CLI11_PARSE(app, argc, argv);
    if (verifyOnly) return verify(input);
    if (output.empty()) {
        std::fprintf(stderr, "obscura-pyramid: give an output file\n");
        return 2;
    }
    auto source = MappedVolumeFile::open(input);
    if (!source) {
        std::fprintf(stderr, "obscura-pyramid: %s\n", source.message().c_str());
        return 1;
    }
    // Level 0's spacing from the header, as the server stores it (a cache
    // with another spacing would be rebuilt there).
    if (auto header = readVolumeHeader(input)) options.spacing = header->spacing;
    int lastTenth = -1;
    options.progress = [&](double f) {
        const int tenth = static_cast<int>(f * 10.0);
        if (tenth != lastTenth) std::fprintf(stderr, "obscura-pyramid: %d%%\n", tenth * 10);
        lastTenth = tenth;
    };
    auto stats = buildPyramid(*source, output, options);
    if (!stats) {
        std::fprintf(stderr, "obscura-pyramid: %s\n", stats.message().c_str());
        return 1;
    }
    const double inMb = static_cast<double>(stats->inputBytes) / 1e6;
    std::printf(
        "input %.1f MB in %.2f s: %.1f MB/s; output %.1f MB (%.1f%%), %d levels, %llu "
        "bricks (%llu constant); peak RSS %.0f MiB\n",
        inMb, stats->seconds, inMb / stats->seconds, static_cast<double>(stats->outputBytes) / 1e6,
        100.0 * static_cast<double>(stats->outputBytes) / static_cast<double>(stats->inputBytes),
        stats->levels, static_cast<unsigned long long>(stats->bricks),
        static_cast<unsigned long long>(stats->constantBricks), peakRssMb());
    return 0;
}
