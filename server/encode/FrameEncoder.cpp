#include "obscura/encode/FrameEncoder.h"

#include <atomic>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <OpenImageIO/imageio.h>
#include <turbojpeg.h>
#include <unistd.h>

namespace obscura {

FrameEncoder::FrameEncoder() : mCompressor(tjInitCompress()) {}

FrameEncoder::~FrameEncoder() {
    if (mCompressor != nullptr) tjDestroy(mCompressor);
}

Result<std::vector<std::uint8_t>> FrameEncoder::encode(std::span<const std::uint8_t> rgba,
                                                       int width, int height,
                                                       protocol::Encoding encoding,
                                                       int jpegQuality) {
    if (width < 1 || height < 1 ||
        rgba.size() != static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 4)
        return makeError("FrameEncoder::encode(): pixel buffer does not match the size");
    switch (encoding) {
        case protocol::Encoding::Raw:
            return std::vector<std::uint8_t>(rgba.begin(), rgba.end());
        case protocol::Encoding::Png:
            return encodePng(rgba, width, height);
        case protocol::Encoding::Jpeg:
            return encodeJpeg(rgba, width, height, jpegQuality);
        case protocol::Encoding::H264:
            // A stream, not a picture: the session's VideoStream encodes it.
            return makeError("FrameEncoder::encode(): h264 needs the session's VideoStream");
    }
    return makeError("FrameEncoder::encode(): unknown encoding");
}

Result<std::vector<std::uint8_t>> FrameEncoder::encodeJpeg(std::span<const std::uint8_t> rgba,
                                                           int width, int height, int quality) {
    if (mCompressor == nullptr) return makeError("FrameEncoder: tjInitCompress failed");
    unsigned char* out = nullptr;
    unsigned long size = 0;
    // 4:2:0 subsampling: the usual trade for interactive streaming.
    const int rc = tjCompress2(mCompressor, rgba.data(), width, 0, height, TJPF_RGBA, &out, &size,
                               TJSAMP_420, quality, TJFLAG_FASTDCT);
    if (rc != 0) {
        if (out != nullptr) tjFree(out);
        return makeError(std::string("FrameEncoder: JPEG encode failed: ") +
                         tjGetErrorStr2(mCompressor));
    }
    std::vector<std::uint8_t> bytes(out, out + size);
    tjFree(out);
    return bytes;
}

Result<std::vector<std::uint8_t>> encodePng(std::span<const std::uint8_t> rgba, int width,
                                            int height) {
    // A temporary file rather than an in-memory proxy: stills are rare, and
    // the file path works with every OpenImageIO build.
    static std::atomic<unsigned> counter{0};
    const std::filesystem::path path =
        std::filesystem::temp_directory_path() /
        ("obscura-still-" + std::to_string(::getpid()) + "-" + std::to_string(counter++) + ".png");
    auto output = OIIO::ImageOutput::create("png");
    if (!output) return makeError("encodePng(): no PNG writer in OpenImageIO");
    OIIO::ImageSpec spec(width, height, 4, OIIO::TypeDesc::UINT8);
    if (!output->open(path.string(), spec)) return makeError("encodePng(): " + output->geterror());
    const bool written = output->write_image(OIIO::TypeDesc::UINT8, rgba.data());
    output->close();
    std::vector<std::uint8_t> bytes;
    if (written) {
        std::ifstream in(path, std::ios::binary);
        bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    }
    std::error_code ignored;
    std::filesystem::remove(path, ignored);
    if (!written || bytes.empty()) return makeError("encodePng(): writing the PNG failed");
    return bytes;
}

Result<std::vector<std::uint8_t>> decodePng(std::span<const std::uint8_t> png, int width,
                                            int height) {
    // A temporary file, as encodePng: the file path works with every
    // OpenImageIO build.
    static std::atomic<unsigned> counter{0};
    const std::filesystem::path path =
        std::filesystem::temp_directory_path() /
        ("obscura-read-" + std::to_string(::getpid()) + "-" + std::to_string(counter++) + ".png");
    {
        std::ofstream out(path, std::ios::binary);
        out.write(reinterpret_cast<const char*>(png.data()),
                  static_cast<std::streamsize>(png.size()));
    }
    std::vector<std::uint8_t> rgba;
    std::string error;
    // The PNG reader only: open() would try every other format on bytes
    // that are not a PNG.
    auto input = OIIO::ImageInput::create("png");
    OIIO::ImageSpec opened;
    if (!input || !input->open(path.string(), opened)) {
        error = "decodePng(): not a PNG";
    } else {
        const OIIO::ImageSpec& spec = input->spec();
        if (spec.width != width || spec.height != height || spec.nchannels != 4) {
            error = "decodePng(): not a " + std::to_string(width) + "x" + std::to_string(height) +
                    " RGBA image";
        } else {
            rgba.resize(static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 4);
            if (!input->read_image(0, 0, 0, 4, OIIO::TypeDesc::UINT8, rgba.data()))
                error = "decodePng(): " + input->geterror();
        }
        input->close();
    }
    std::error_code ignored;
    std::filesystem::remove(path, ignored);
    if (!error.empty()) return makeError(error);
    return rgba;
}

}  // namespace obscura
