#pragma once
// Resource limits of a server, with the defaults of PROTOCOL.md "Limits". The
// decoders enforce the ones a single message can violate; the server enforces
// the rest (sessions, rate, idle time). Sent to clients in `welcome`.
#include <cstdint>

namespace obscura::protocol {

struct Limits {
    std::uint32_t maxMessageBytes = 1u << 20;      // one JSON control message
    std::uint32_t maxJsonDepth = 32;               // nesting of arrays/objects
    std::uint32_t maxStringBytes = 4096;           // any string field except base64 data
    std::uint32_t maxViewport = 8192;              // width and height, each
    std::uint64_t maxPixels = 8192ull * 8192ull;   // width * height
    std::uint64_t maxUploadBytes = 1ull << 30;     // one uploaded dataset
    std::uint32_t maxUploadChunkBytes = 1u << 19;  // decoded bytes of one chunk
    std::uint64_t maxVolumeBytes = 4ull << 30;     // voxel buffers one dataset load may hold
    std::uint32_t maxTfPoints = 256;               // transfer-function control points
    std::uint32_t maxInputRate = 240;              // client messages per second, sustained
    std::uint32_t maxInputBurst = 480;             // messages allowed above the rate at once
    std::uint32_t maxSessions = 16;                // concurrent sessions per server
    std::uint32_t maxViewersPerSession = 8;        // join_session viewers per session
    std::uint32_t maxFramesInFlight = 2;           // frames sent but not acknowledged (per view)
    std::uint32_t maxViews = 8;                    // slice views per session (set_view)
    std::uint32_t idleTimeoutSeconds = 300;  // no input for this long closes a session; 0: never

    // A frame payload may not exceed the raw RGBA size of the largest viewport
    // plus slack for PNG/JPEG overhead on incompressible images.
    std::uint64_t maxFramePayloadBytes() const { return maxPixels * 4 + (1u << 20); }

    bool operator==(const Limits&) const = default;
};

}  // namespace obscura::protocol
