#pragma once
// The fixed little-endian header of every binary frame message (PROTOCOL.md
// "Frames"): header, then exactly payloadSize bytes of encoded image.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "obscura/protocol/Expected.h"
#include "obscura/protocol/Limits.h"
#include "obscura/protocol/Types.h"
#include "obscura/protocol/Version.h"

namespace obscura::protocol {

// "OBSF" as bytes on the wire.
inline constexpr std::array<std::uint8_t, 4> FRAME_MAGIC{'O', 'B', 'S', 'F'};
// Size of the version-1 header; a header may declare more (headerSize) for
// fields appended later, which older decoders skip.
inline constexpr std::size_t FRAME_HEADER_SIZE = 48;
// With `view_id` appended (frames of slice views, sessions that sent the
// "views" capability): the largest header this version writes.
inline constexpr std::size_t FRAME_HEADER_VIEWS_SIZE = 52;

enum FrameFlags : std::uint8_t {
    FRAME_INTERACTIVE = 1u << 0,  // reduced quality while the user interacts
    FRAME_FINAL = 1u << 1,        // full quality for the current state
    FRAME_PROGRESSIVE = 1u << 2,  // one pass of a refinement; more may follow
    FRAME_CHECKSUM = 1u << 3,     // `checksum` holds the pixel CRC-32
    FRAME_SCREENSHOT = 1u << 4,   // the answer to a `screenshot`
    FRAME_ANNOTATED = 1u << 5,    // screenshot {annotate}: the annotated copy, no checksum
    FRAME_KEYFRAME = 1u << 6,     // video: an IDR access unit, decodable on its own
};

struct FrameHeader {
    std::uint16_t version = static_cast<std::uint16_t>(PROTOCOL_VERSION);
    std::uint16_t headerSize = static_cast<std::uint16_t>(FRAME_HEADER_SIZE);
    std::uint32_t frameId = 0;
    std::uint32_t inputSeq = 0;  // the last client seq this frame reflects
    std::uint32_t width = 0;
    std::uint32_t height = 0;
    Encoding encoding = Encoding::Jpeg;
    std::uint8_t flags = 0;  // FrameFlags; unknown bits are ignored
    std::uint16_t pass = 0;  // progressive: this pass, 0-based
    std::uint32_t renderUs = 0;
    std::uint32_t encodeUs = 0;
    std::uint32_t checksum = 0;  // CRC-32 of the decoded RGBA8 pixels (Crc32.h)
    std::uint32_t payloadSize = 0;
    std::uint16_t passCount = 0;  // progressive: passes planned, 0 if unknown
    // headerSize >= 52: the slice view the frame shows (0 = the 3D view).
    std::uint16_t viewId = 0;
    bool operator==(const FrameHeader&) const = default;
};

// The header bytes, for writing header and a shared payload buffer without a
// copy: the 48-byte layout, or the 52-byte one with view_id when
// header.headerSize is at least 52.
std::vector<std::uint8_t> encodeFrameHeader(const FrameHeader& header);

// Header and payload in one buffer; sets payloadSize from the payload.
std::vector<std::uint8_t> encodeFrame(FrameHeader header, std::span<const std::uint8_t> payload);

// Decodes and checks a header (magic, version, sizes against limits) from the
// start of bytes; trailing bytes are not looked at.
Expected<FrameHeader> decodeFrameHeader(std::span<const std::uint8_t> bytes,
                                        const Limits& limits = {});

struct FrameView {
    FrameHeader header;
    std::span<const std::uint8_t> payload;  // points into the decoded buffer
};

// A whole frame message: the header plus a payload of exactly payloadSize
// bytes (for raw, exactly width*height*4).
Expected<FrameView> decodeFrame(std::span<const std::uint8_t> bytes, const Limits& limits = {});

// Whether decoded RGBA8 pixels match a frame's checksum; true when the frame
// carries none.
bool checksumMatches(const FrameHeader& header, std::span<const std::uint8_t> rgba);

}  // namespace obscura::protocol
