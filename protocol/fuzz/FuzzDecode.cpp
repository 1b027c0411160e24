// libFuzzer entry point: every decoder of untrusted bytes must return a
// result for any input, never crash, hang or trip a sanitizer. A message that
// decodes must also survive an encode/decode round trip unchanged, which
// catches encoders that emit what decoders refuse.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <span>
#include <string_view>

#include "obscura/protocol/ClientCodec.h"
#include "obscura/protocol/FrameHeader.h"
#include "obscura/protocol/ServerCodec.h"
#include "obscura/protocol/UploadChunkFrame.h"

using namespace obscura::protocol;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string_view text(reinterpret_cast<const char*>(data), size);
    const std::span<const std::uint8_t> bytes(data, size);

    if (auto client = decodeClientMessage(text)) {
        auto again = decodeClientMessage(encodeClientMessage(client->message));
        if (!again || !(again->message == client->message)) std::abort();
    }
    if (auto server = decodeServerMessage(text)) {
        auto again = decodeServerMessage(encodeServerMessage(server->message));
        if (!again || !(again->message == server->message)) std::abort();
    }
    if (auto frame = decodeFrame(bytes)) {
        (void)checksumMatches(frame->header, frame->payload);
    }
    (void)decodeFrameHeader(bytes);
    (void)decodeUploadChunkFrame(bytes);
    return 0;
}
