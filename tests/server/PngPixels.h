#pragma once
// RGBA8 pixels (top row first) of a PNG frame payload, through a temporary
// file so it works with every OpenImageIO build; empty when it is not an
// RGBA PNG.
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <OpenImageIO/imageio.h>
#include <unistd.h>

namespace obscura::test {

inline std::vector<std::uint8_t> pngPixels(const std::vector<std::uint8_t>& png) {
    static int counter = 0;
    const auto path =
        std::filesystem::temp_directory_path() / ("obscura-png-test-" + std::to_string(::getpid()) +
                                                  "-" + std::to_string(++counter) + ".png");
    std::ofstream(path, std::ios::binary)
        .write(reinterpret_cast<const char*>(png.data()), static_cast<std::streamsize>(png.size()));
    std::vector<std::uint8_t> rgba;
    if (auto in = OIIO::ImageInput::open(path.string())) {
        const auto& spec = in->spec();
        rgba.resize(static_cast<std::size_t>(spec.width) * static_cast<std::size_t>(spec.height) *
                    4);
        if (spec.nchannels != 4 || !in->read_image(0, 0, 0, 4, OIIO::TypeDesc::UINT8, rgba.data()))
            rgba.clear();
        in->close();
    }
    std::error_code ignored;
    std::filesystem::remove(path, ignored);
    return rgba;
}

}  // namespace obscura::test
