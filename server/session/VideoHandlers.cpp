// Video streaming (PROTOCOL.md section 5.1): which encodings this server
// sends, the check that a client decodes the one it asks for, and
// request_keyframe. The stream itself lives in the render service
// (VideoStream, one per session).
#include <algorithm>

#include "obscura/encode/VideoEncoder.h"
#include "obscura/session/Session.h"

namespace obscura {

using protocol::Encoding;
using protocol::ErrorCode;

std::vector<Encoding> Session::serverEncodings() {
    std::vector<Encoding> encodings{Encoding::Jpeg, Encoding::Png, Encoding::Raw};
    // FFmpeg built without an H.264 encoder: the server does not offer it.
    static const bool video = VideoEncoder::available();
    if (video) encodings.push_back(Encoding::H264);
    return encodings;
}

bool Session::refuseEncoding(std::uint32_t seq, Encoding encoding) {
    const auto offered = serverEncodings();
    if (std::find(offered.begin(), offered.end(), encoding) == offered.end()) {
        sendError(
            seq, ErrorCode::Unsupported,
            std::string("this server does not send ") + std::string(protocol::toString(encoding)),
            "encoding");
        return true;
    }
    // Sent to a client that cannot decode it, a stream would only be noise;
    // the older encodings every client decodes.
    const bool video = encoding == Encoding::H264;
    if (video && std::find(mClientEncodings.begin(), mClientEncodings.end(), encoding) ==
                     mClientEncodings.end()) {
        sendError(seq, ErrorCode::BadValue, "h264 needs \"h264\" in hello.encodings", "encoding");
        return true;
    }
    return false;
}

void Session::on(std::uint32_t, const protocol::RequestKeyframe&) {
    mContext.renderService.requestKeyframe(mClientId);
}

}  // namespace obscura
