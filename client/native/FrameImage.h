#pragma once
// Decodes frame payloads (raw RGBA8, JPEG, PNG) to RGBA8 and writes PNG
// files. JPEG goes through the client library (libturbojpeg), PNG through
// libpng's simplified API: nothing here links server code.
#include <span>
#include <string>

#include "obscura/client/Client.h"
#include "obscura/protocol/Expected.h"
#include "obscura/protocol/FrameHeader.h"

namespace obscura::native {

using client::RgbaImage;

protocol::Expected<RgbaImage, std::string> decodePng(std::span<const std::uint8_t> png);

// Decodes a frame's payload and checks its size against the header (and the
// pixel checksum when the frame carries one).
protocol::Expected<RgbaImage, std::string> decodeFrameImage(const protocol::FrameHeader& header,
                                                            std::span<const std::uint8_t> payload);

// Writes RGBA8 (top row first) as a PNG file.
protocol::Expected<void, std::string> writePng(const std::string& path, const RgbaImage& image);

}  // namespace obscura::native
