#include "FrameImage.h"

#include <cstring>

#include <png.h>

namespace obscura::native {

protocol::Expected<RgbaImage, std::string> decodePng(std::span<const std::uint8_t> png) {
    png_image image;
    std::memset(&image, 0, sizeof image);
    image.version = PNG_IMAGE_VERSION;
    if (png_image_begin_read_from_memory(&image, png.data(), png.size()) == 0)
        return std::string("decodePng(): ") + image.message;
    image.format = PNG_FORMAT_RGBA;
    RgbaImage decoded;
    decoded.width = static_cast<int>(image.width);
    decoded.height = static_cast<int>(image.height);
    decoded.rgba.resize(PNG_IMAGE_SIZE(image));
    if (png_image_finish_read(&image, nullptr, decoded.rgba.data(), 0, nullptr) == 0) {
        std::string error = std::string("decodePng(): ") + image.message;
        png_image_free(&image);
        return error;
    }
    return decoded;
}

protocol::Expected<RgbaImage, std::string> decodeFrameImage(const protocol::FrameHeader& header,
                                                            std::span<const std::uint8_t> payload) {
    protocol::Expected<RgbaImage, std::string> image = std::string("unknown encoding");
    switch (header.encoding) {
        case protocol::Encoding::Raw: {
            RgbaImage raw;
            raw.width = static_cast<int>(header.width);
            raw.height = static_cast<int>(header.height);
            raw.rgba.assign(payload.begin(), payload.end());
            image = std::move(raw);
            break;
        }
        case protocol::Encoding::Jpeg:
            image = client::decodeJpeg(payload);
            break;
        case protocol::Encoding::Png:
            image = decodePng(payload);
            break;
        case protocol::Encoding::H264:
            // Not a picture on its own: a stream needs client::VideoDecoder.
            image = std::string("decodeFrameImage(): h264 frames need the stream's decoder");
            break;
    }
    if (!image.ok()) return image;
    if (image->width != static_cast<int>(header.width) ||
        image->height != static_cast<int>(header.height) ||
        image->rgba.size() != static_cast<std::size_t>(image->width) * image->height * 4)
        return std::string("decodeFrameImage(): frame ") + std::to_string(header.frameId) +
               " decodes to " + std::to_string(image->width) + "x" + std::to_string(image->height) +
               ", header says " + std::to_string(header.width) + "x" +
               std::to_string(header.height);
    if (!protocol::checksumMatches(header, image->rgba))
        return std::string("decodeFrameImage(): frame ") + std::to_string(header.frameId) +
               " fails its pixel checksum";
    return image;
}

protocol::Expected<void, std::string> writePng(const std::string& path, const RgbaImage& image) {
    png_image png;
    std::memset(&png, 0, sizeof png);
    png.version = PNG_IMAGE_VERSION;
    png.width = static_cast<png_uint_32>(image.width);
    png.height = static_cast<png_uint_32>(image.height);
    png.format = PNG_FORMAT_RGBA;
    if (png_image_write_to_file(&png, path.c_str(), 0, image.rgba.data(), 0, nullptr) == 0)
        return std::string("writePng(") + path + "): " + png.message;
    return {};
}

}  // namespace obscura::native
