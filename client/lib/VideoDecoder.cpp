#include "obscura/client/VideoDecoder.h"

#include <cstring>

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavutil/frame.h>
#include <libswscale/swscale.h>
}

namespace obscura::client {

namespace {

struct CodecContextDeleter {
    void operator()(AVCodecContext* c) const { avcodec_free_context(&c); }
};
struct FrameDeleter {
    void operator()(AVFrame* f) const { av_frame_free(&f); }
};
struct PacketDeleter {
    void operator()(AVPacket* p) const { av_packet_free(&p); }
};
struct SwsDeleter {
    void operator()(SwsContext* s) const { sws_freeContext(s); }
};

}  // namespace

struct VideoDecoder::Impl {
    std::unique_ptr<AVCodecContext, CodecContextDeleter> codec;
    std::unique_ptr<AVFrame, FrameDeleter> frame;
    std::unique_ptr<AVPacket, PacketDeleter> packet;
    std::unique_ptr<SwsContext, SwsDeleter> sws;
    int swsWidth = 0, swsHeight = 0, swsFormat = -1;
};

VideoDecoder::VideoDecoder() : mImpl(std::make_unique<Impl>()) {
    const AVCodec* codec = avcodec_find_decoder(AV_CODEC_ID_H264);
    if (codec == nullptr) return;
    mImpl->codec.reset(avcodec_alloc_context3(codec));
    if (!mImpl->codec) return;
    // One picture in, one out: frame threads would hold pictures back.
    mImpl->codec->thread_count = 1;
    mImpl->codec->flags |= AV_CODEC_FLAG_LOW_DELAY;
    if (avcodec_open2(mImpl->codec.get(), codec, nullptr) < 0) mImpl->codec.reset();
    mImpl->frame.reset(av_frame_alloc());
    mImpl->packet.reset(av_packet_alloc());
}

VideoDecoder::~VideoDecoder() = default;

bool VideoDecoder::opened() const {
    return mImpl->codec && mImpl->frame && mImpl->packet;
}

bool VideoDecoder::available() {
    static const bool opens = VideoDecoder().opened();
    return opens;
}

protocol::Expected<RgbaImage, std::string> VideoDecoder::decode(
    std::span<const std::uint8_t> accessUnit, bool keyframe, int width, int height) {
    Impl& d = *mImpl;
    if (!opened()) return std::string("no H.264 decoder in libavcodec");
    if (mAwaitsKeyframe && !keyframe) return std::string("a delta frame before a keyframe");
    if (accessUnit.empty() || width < 1 || height < 1) return std::string("empty frame");
    if (av_new_packet(d.packet.get(), static_cast<int>(accessUnit.size())) < 0)
        return std::string("out of memory");
    std::memcpy(d.packet->data, accessUnit.data(), accessUnit.size());
    const int sent = avcodec_send_packet(d.codec.get(), d.packet.get());
    av_packet_unref(d.packet.get());
    const int got = sent < 0 ? sent : avcodec_receive_frame(d.codec.get(), d.frame.get());
    if (got < 0) {
        mAwaitsKeyframe = true;
        return std::string("the access unit did not decode");
    }
    mAwaitsKeyframe = false;
    AVFrame* f = d.frame.get();
    if (f->width < width || f->height < height) {
        av_frame_unref(f);
        return std::string("the picture is smaller than the frame header says");
    }
    if (!d.sws || d.swsWidth != width || d.swsHeight != height || d.swsFormat != f->format) {
        // Exact rounding and chroma interpolated for every pixel: the fast
        // defaults cost 0.004 SSIM of the server's frames (docs/streaming.md).
        d.sws.reset(sws_getContext(
            width, height, static_cast<AVPixelFormat>(f->format), width, height, AV_PIX_FMT_RGBA,
            SWS_BILINEAR | SWS_ACCURATE_RND | SWS_FULL_CHR_H_INT, nullptr, nullptr, nullptr));
        d.swsWidth = width;
        d.swsHeight = height;
        d.swsFormat = f->format;
    }
    if (!d.sws) {
        av_frame_unref(f);
        return std::string("no YUV to RGBA converter");
    }
    RgbaImage image;
    image.width = width;
    image.height = height;
    image.rgba.resize(static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 4);
    std::uint8_t* dst[1] = {image.rgba.data()};
    const int dstStride[1] = {width * 4};
    // Only the top-left width x height: the rest is the encoder's padding.
    sws_scale(d.sws.get(), f->data, f->linesize, 0, height, dst, dstStride);
    av_frame_unref(f);
    return image;
}

}  // namespace obscura::client
