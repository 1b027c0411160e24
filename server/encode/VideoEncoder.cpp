#include "obscura/encode/VideoEncoder.h"

#include <algorithm>
#include <atomic>
#include <cstring>
#include <mutex>
#include <thread>

#include <spdlog/spdlog.h>

#include "LibavHandles.h"

extern "C" {
#include <libavutil/log.h>
#include <libavutil/opt.h>
}

namespace obscura {

namespace {

std::string averror(int code) {
    char text[AV_ERROR_MAX_STRING_SIZE] = {};
    av_strerror(code, text, sizeof(text));
    return text;
}

// NVENC is looked for once per process: a GPU without it (A100, H100, or
// none) fails the same way every time, and a failed open costs milliseconds.
std::atomic<int> gNvencState{0};  // 0 untried, 1 works, -1 missing

bool setOption(AVCodecContext* c, const char* name, const char* value) {
    return av_opt_set(c->priv_data, name, value, 0) >= 0;
}

// The bitrate cap, unless set: 0.3 bits per pixel at the VBV's frame rate,
// at least 2 Mbit/s (small pictures need more bits per pixel: a 48x36
// frame would get 180-byte keyframes, a grey blur).
std::int64_t maxBitrate(int width, int height, const VideoSettings& s) {
    if (s.maxBitrateKbps > 0) return std::int64_t{s.maxBitrateKbps} * 1000;
    const auto perPixel = static_cast<std::int64_t>(0.3 * width * height * std::max(1, s.fps));
    return std::max<std::int64_t>(perPixel, 2'000'000);
}

libav::CodecContext makeContext(const AVCodec* codec, int width, int height,
                                const VideoSettings& s) {
    libav::CodecContext c(avcodec_alloc_context3(codec));
    if (!c) return c;
    c->width = width;
    c->height = height;
    c->pix_fmt = AV_PIX_FMT_YUV420P;
    c->time_base = AVRational{1, std::max(1, s.fps)};
    c->framerate = AVRational{std::max(1, s.fps), 1};
    c->max_b_frames = 0;  // every access unit shows at once, in order
    // IDRs come on request (join, loss, size change); this is the backstop.
    c->gop_size = std::max(1, s.keyframeInterval);
    c->rc_max_rate = maxBitrate(width, height, s);
    // Never above the cap: a target over it would only fill the VBV.
    if (s.bitrateKbps > 0)
        c->bit_rate = std::min<std::int64_t>(std::int64_t{s.bitrateKbps} * 1000, c->rc_max_rate);
    // Four frames of the cap (133 ms at 30 Hz): a burst queues no more than
    // that, yet a keyframe after delta frames still gets the bits it needs
    // (with two frames' worth, x264 starved IDRs to a blur).
    c->rc_buffer_size = static_cast<int>(4 * c->rc_max_rate / std::max(1, s.fps));
    // BT.601 limited range, written into the SPS so every decoder
    // (WebCodecs included) converts back with the matrix used here.
    c->colorspace = AVCOL_SPC_SMPTE170M;
    c->color_primaries = AVCOL_PRI_SMPTE170M;
    c->color_trc = AVCOL_TRC_SMPTE170M;
    c->color_range = AVCOL_RANGE_MPEG;
    setOption(c.get(), "forced-idr", "1");  // a forced I picture is an IDR
    return c;
}

libav::CodecContext openX264(int width, int height, const VideoSettings& s) {
    const AVCodec* codec = avcodec_find_encoder_by_name("libx264");
    if (codec == nullptr) return nullptr;
    auto c = makeContext(codec, width, height, s);
    if (!c) return c;
    // Sliced threads (zerolatency) keep one picture in, one access unit out.
    c->thread_count = static_cast<int>(std::clamp(std::thread::hardware_concurrency(), 1u, 4u));
    setOption(c.get(), "preset", s.preset.c_str());
    setOption(c.get(), "tune", "zerolatency");
    // A target bitrate makes it ABR; otherwise CRF under the VBV cap.
    if (s.bitrateKbps <= 0) setOption(c.get(), "crf", std::to_string(s.crf).c_str());
    if (avcodec_open2(c.get(), codec, nullptr) < 0) return nullptr;
    static std::once_flag told;
    std::call_once(told, [&] {
        spdlog::info(
            "video: libx264 preset {}, {}, cap {} kbit/s, a keyframe at least every {} frames",
            s.preset,
            s.bitrateKbps > 0 ? std::to_string(c->bit_rate / 1000) + " kbit/s average"
                              : "crf " + std::to_string(s.crf),
            c->rc_max_rate / 1000, c->gop_size);
    });
    return c;
}

libav::CodecContext openNvenc(int width, int height, const VideoSettings& s) {
    const AVCodec* codec = avcodec_find_encoder_by_name("h264_nvenc");
    if (codec == nullptr) return nullptr;
    auto c = makeContext(codec, width, height, s);
    if (!c) return c;
    if (c->bit_rate <= 0) c->bit_rate = c->rc_max_rate / 2;
    setOption(c.get(), "preset", "p2");
    setOption(c.get(), "tune", "ull");
    setOption(c.get(), "zerolatency", "1");
    setOption(c.get(), "delay", "0");
    setOption(c.get(), "rc", "vbr");
    if (avcodec_open2(c.get(), codec, nullptr) < 0) return nullptr;
    return c;
}

// NVENC first when allowed and not known missing; libx264 otherwise.
libav::CodecContext openCodec(int width, int height, const VideoSettings& s) {
    // libav's own log is for its command-line tools: our errors are Results.
    static std::once_flag quiet;
    std::call_once(quiet, [] { av_log_set_level(AV_LOG_FATAL); });
    const bool tryNvenc = (s.codec == "h264_nvenc" || s.codec == "auto") && gNvencState >= 0;
    if (tryNvenc) {
        if (auto c = openNvenc(width, height, s)) {
            gNvencState = 1;
            return c;
        }
        // Asked for by name, its absence is worth a warning; on "auto" it is
        // the usual case (data-centre GPUs have no NVENC).
        if (gNvencState.exchange(-1) == 0) {
            if (s.codec == "h264_nvenc")
                spdlog::warn(
                    "video: video_encoder h264_nvenc does not open here (no NVENC on "
                    "this GPU or in this FFmpeg); falling back to libx264");
            else
                spdlog::info("video: h264_nvenc is not available here; encoding with libx264");
        }
    }
    return openX264(width, height, s);
}

// Fills the even padding column and row of a plane by repeating the last
// real pixel, so the encoder sees no edge there.
void padPlane(std::uint8_t* plane, int stride, int width, int height, int paddedW, int paddedH) {
    if (paddedW > width)
        for (int y = 0; y < height; ++y) plane[y * stride + width] = plane[y * stride + width - 1];
    if (paddedH > height)
        std::memcpy(plane + height * stride, plane + (height - 1) * stride,
                    static_cast<std::size_t>(paddedW));
}

}  // namespace

struct VideoEncoder::Impl {
    libav::CodecContext codec;
    libav::Frame frame;
    libav::Packet packet;
    libav::Sws sws;
    std::int64_t pts = 0;
    std::int64_t maxRate = 0;  // the cap the encoder opened with
    int fps = 30;
    double rateFactor = 1.0;
};

VideoEncoder::VideoEncoder(std::unique_ptr<Impl> impl, int width, int height, std::string name)
    : mImpl(std::move(impl)), mWidth(width), mHeight(height), mCodecName(std::move(name)) {}

VideoEncoder::~VideoEncoder() = default;

bool VideoEncoder::available() {
    return avcodec_find_encoder_by_name("libx264") != nullptr ||
           avcodec_find_encoder_by_name("h264_nvenc") != nullptr;
}

Result<std::unique_ptr<VideoEncoder>> VideoEncoder::open(int width, int height,
                                                         const VideoSettings& settings) {
    if (width < 1 || height < 1) return makeError("VideoEncoder::open(): empty frame size");
    const int paddedW = width + (width & 1);
    const int paddedH = height + (height & 1);
    auto impl = std::make_unique<Impl>();
    impl->codec = openCodec(paddedW, paddedH, settings);
    if (!impl->codec) return makeError("VideoEncoder::open(): no H.264 encoder opens");
    impl->frame.reset(av_frame_alloc());
    impl->packet.reset(av_packet_alloc());
    if (!impl->frame || !impl->packet) return makeError("VideoEncoder::open(): out of memory");
    impl->frame->format = AV_PIX_FMT_YUV420P;
    impl->frame->width = paddedW;
    impl->frame->height = paddedH;
    if (const int rc = av_frame_get_buffer(impl->frame.get(), 0); rc < 0)
        return makeError("VideoEncoder::open(): " + averror(rc));
    // The real size converts; padding is filled by padPlane. Exact rounding and
    // chroma filtered from every input pixel: swscale's fast defaults alone
    // cost 0.004 SSIM, which lossless coding cannot win back (docs/streaming.md).
    impl->sws.reset(sws_getContext(
        width, height, AV_PIX_FMT_RGBA, width, height, AV_PIX_FMT_YUV420P,
        SWS_BILINEAR | SWS_ACCURATE_RND | SWS_FULL_CHR_H_INP, nullptr, nullptr, nullptr));
    if (!impl->sws) return makeError("VideoEncoder::open(): no RGBA to YUV converter");
    impl->maxRate = impl->codec->rc_max_rate;
    impl->fps = std::max(1, settings.fps);
    std::string name = impl->codec->codec->name;
    return std::unique_ptr<VideoEncoder>(
        new VideoEncoder(std::move(impl), width, height, std::move(name)));
}

void VideoEncoder::setBitrateFactor(double factor) {
    factor = std::clamp(factor, 0.01, 1.0);
    if (factor == mImpl->rateFactor) return;
    mImpl->rateFactor = factor;
    // libavcodec's libx264 wrapper compares these with x264's at every
    // frame and reconfigures the rate control when they differ. FFmpeg's
    // NVENC wrapper does the same where the driver supports a dynamic
    // bitrate; untested here (no GPU with NVENC was lent).
    AVCodecContext* c = mImpl->codec.get();
    c->rc_max_rate = std::max<std::int64_t>(
        MIN_ADAPTED_BITRATE,
        static_cast<std::int64_t>(static_cast<double>(mImpl->maxRate) * factor));
    c->rc_buffer_size = static_cast<int>(4 * c->rc_max_rate / mImpl->fps);
    if (c->bit_rate > 0) c->bit_rate = c->rc_max_rate / 2;
}

std::int64_t VideoEncoder::bitrateCap() const {
    return mImpl->codec->rc_max_rate;
}

Result<VideoPacket> VideoEncoder::encode(std::span<const std::uint8_t> rgba, bool forceKeyframe) {
    if (rgba.size() != static_cast<std::size_t>(mWidth) * static_cast<std::size_t>(mHeight) * 4)
        return makeError("VideoEncoder::encode(): pixel buffer does not match the size");
    AVFrame* f = mImpl->frame.get();
    if (const int rc = av_frame_make_writable(f); rc < 0)
        return makeError("VideoEncoder::encode(): " + averror(rc));
    const std::uint8_t* src[1] = {rgba.data()};
    const int srcStride[1] = {mWidth * 4};
    sws_scale(mImpl->sws.get(), src, srcStride, 0, mHeight, f->data, f->linesize);
    padPlane(f->data[0], f->linesize[0], mWidth, mHeight, f->width, f->height);
    padPlane(f->data[1], f->linesize[1], (mWidth + 1) / 2, (mHeight + 1) / 2, f->width / 2,
             f->height / 2);
    padPlane(f->data[2], f->linesize[2], (mWidth + 1) / 2, (mHeight + 1) / 2, f->width / 2,
             f->height / 2);
    f->pts = mImpl->pts++;
    f->pict_type = forceKeyframe ? AV_PICTURE_TYPE_I : AV_PICTURE_TYPE_NONE;
    if (const int rc = avcodec_send_frame(mImpl->codec.get(), f); rc < 0)
        return makeError("VideoEncoder::encode(): " + averror(rc));
    VideoPacket out;
    AVPacket* p = mImpl->packet.get();
    while (true) {
        const int rc = avcodec_receive_packet(mImpl->codec.get(), p);
        if (rc == AVERROR(EAGAIN) || rc == AVERROR_EOF) break;
        if (rc < 0) return makeError("VideoEncoder::encode(): " + averror(rc));
        out.bytes.insert(out.bytes.end(), p->data, p->data + p->size);
        out.keyframe = out.keyframe || (p->flags & AV_PKT_FLAG_KEY) != 0;
        av_packet_unref(p);
    }
    // Zero-latency settings give one access unit per picture; an encoder
    // that holds one back would shift every frame's content by one.
    if (out.bytes.empty()) return makeError("VideoEncoder::encode(): the encoder held the frame");
    return out;
}

}  // namespace obscura
