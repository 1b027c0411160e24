// H.264 frames (server/encode/VideoEncoder, VideoStream): synthetic frames
// through libx264 and back through the client's libavcodec decoder. The
// decoded pictures must match the input within a PSNR bound, the stream
// must start with an Annex-B IDR carrying its SPS, and keyframes come when
// asked for, decodable by a decoder that saw nothing before them.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "obscura/client/VideoDecoder.h"
#include "obscura/encode/EncoderPool.h"
#include "obscura/encode/VideoEncoder.h"
#include "obscura/encode/VideoStream.h"

namespace obscura {
namespace {

// A smooth shaded disc on a gradient that moves with `t`: like a rendered
// volume, mostly smooth, with one sharp silhouette.
std::vector<std::uint8_t> syntheticFrame(int width, int height, int t) {
    std::vector<std::uint8_t> rgba(static_cast<std::size_t>(width) * height * 4);
    const double cx = width * (0.4 + 0.01 * t), cy = height * 0.5, r = height * 0.3;
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            const double d = std::hypot(x - cx, y - cy) / r;
            std::uint8_t* p = &rgba[(static_cast<std::size_t>(y) * width + x) * 4];
            const double shade = d < 1.0 ? 200.0 * std::sqrt(1.0 - d * d) + 40.0 : 0.0;
            p[0] = static_cast<std::uint8_t>(std::min(255.0, shade + 20.0 * x / width));
            p[1] = static_cast<std::uint8_t>(std::min(255.0, shade * 0.8 + 30.0 * y / height));
            p[2] = static_cast<std::uint8_t>(std::min(255.0, shade * 0.6 + 40.0));
            p[3] = 255;
        }
    return rgba;
}

double psnrRgb(const std::vector<std::uint8_t>& a, const std::vector<std::uint8_t>& b) {
    double sum = 0.0;
    std::size_t n = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
        if (i % 4 == 3) continue;
        const double d = static_cast<double>(a[i]) - b[i];
        sum += d * d;
        ++n;
    }
    const double mse = sum / static_cast<double>(n);
    return mse <= 0.0 ? 100.0 : 10.0 * std::log10(255.0 * 255.0 / mse);
}

// The NAL unit types of an Annex-B access unit, in order.
std::vector<int> nalTypes(const std::vector<std::uint8_t>& au) {
    std::vector<int> types;
    for (std::size_t i = 0; i + 3 < au.size(); ++i)
        if (au[i] == 0 && au[i + 1] == 0 && au[i + 2] == 1) {
            types.push_back(au[i + 3] & 0x1F);
            i += 2;
        }
    return types;
}

bool contains(const std::vector<int>& v, int x) {
    return std::find(v.begin(), v.end(), x) != v.end();
}

TEST(VideoEncoder, StreamStartsWithAnAnnexBIdrCarryingItsParameterSets) {
    ASSERT_TRUE(VideoEncoder::available());
    auto encoder = VideoEncoder::open(320, 240, {});
    ASSERT_TRUE(encoder) << encoder.message();
    auto first = (*encoder)->encode(syntheticFrame(320, 240, 0), false);
    ASSERT_TRUE(first) << first.message();
    EXPECT_TRUE(first->keyframe);
    ASSERT_GE(first->bytes.size(), 5u);
    EXPECT_EQ(first->bytes[0], 0);
    EXPECT_EQ(first->bytes[1], 0);
    const auto types = nalTypes(first->bytes);
    EXPECT_TRUE(contains(types, 7)) << "SPS in-band";
    EXPECT_TRUE(contains(types, 8)) << "PPS in-band";
    EXPECT_TRUE(contains(types, 5)) << "IDR slice";
    auto second = (*encoder)->encode(syntheticFrame(320, 240, 1), false);
    ASSERT_TRUE(second) << second.message();
    EXPECT_FALSE(second->keyframe);
    EXPECT_FALSE(contains(nalTypes(second->bytes), 5));
    EXPECT_LT(second->bytes.size(), first->bytes.size());
}

TEST(VideoEncoder, DecodesBackWithinThePsnrBoundAtAnOddSize) {
    // Odd on both axes: padded to even for 4:2:0, cropped back by the decoder.
    const int w = 201, h = 151;
    auto encoder = VideoEncoder::open(w, h, {});
    ASSERT_TRUE(encoder) << encoder.message();
    client::VideoDecoder decoder;
    for (int t = 0; t < 8; ++t) {
        const auto frame = syntheticFrame(w, h, t);
        auto packet = (*encoder)->encode(frame, false);
        ASSERT_TRUE(packet) << packet.message();
        auto image = decoder.decode(packet->bytes, packet->keyframe, w, h);
        ASSERT_TRUE(image) << image.error();
        ASSERT_EQ(image->width, w);
        ASSERT_EQ(image->height, h);
        // crf 23 on a smooth image: measured about 40 dB.
        EXPECT_GT(psnrRgb(frame, image->rgba), 34.0) << "frame " << t;
    }
}

// With lossless coding (CRF 0) only the colour conversion is left: RGB to
// limited-range BT.601 4:2:0 on the server, back on the client. Exact
// rounding and chroma filtered from every pixel (VideoEncoder, the client's
// VideoDecoder) measured PSNR 50.3 dB here; swscale's fast defaults 44.9 dB.
TEST(VideoEncoder, LosslessCodingLeavesOnlyAnAccurateColourConversion) {
    VideoSettings settings;
    settings.crf = 0;
    settings.maxBitrateKbps = 400000;
    auto encoder = VideoEncoder::open(320, 240, settings);
    ASSERT_TRUE(encoder) << encoder.message();
    client::VideoDecoder decoder;
    const auto frame = syntheticFrame(320, 240, 0);
    auto packet = (*encoder)->encode(frame, false);
    ASSERT_TRUE(packet) << packet.message();
    auto image = decoder.decode(packet->bytes, packet->keyframe, 320, 240);
    ASSERT_TRUE(image) << image.error();
    const double psnr = psnrRgb(frame, image->rgba);
    RecordProperty("psnr", std::to_string(psnr));
    EXPECT_GT(psnr, 48.0);
}

TEST(VideoEncoder, ForcedKeyframeDecodesWithoutTheFramesBeforeIt) {
    auto encoder = VideoEncoder::open(160, 120, {});
    ASSERT_TRUE(encoder) << encoder.message();
    for (int t = 0; t < 3; ++t) ASSERT_TRUE((*encoder)->encode(syntheticFrame(160, 120, t), false));
    const auto frame = syntheticFrame(160, 120, 3);
    auto key = (*encoder)->encode(frame, true);
    ASSERT_TRUE(key) << key.message();
    EXPECT_TRUE(key->keyframe);
    EXPECT_TRUE(contains(nalTypes(key->bytes), 7));
    client::VideoDecoder fresh;  // joins here, like a viewer
    auto image = fresh.decode(key->bytes, true, 160, 120);
    ASSERT_TRUE(image) << image.error();
    EXPECT_GT(psnrRgb(frame, image->rgba), 34.0);
}

TEST(VideoDecoder, RefusesDeltaFramesBeforeAKeyframe) {
    auto encoder = VideoEncoder::open(160, 120, {});
    ASSERT_TRUE(encoder) << encoder.message();
    ASSERT_TRUE((*encoder)->encode(syntheticFrame(160, 120, 0), false));
    auto delta = (*encoder)->encode(syntheticFrame(160, 120, 1), false);
    ASSERT_TRUE(delta);
    client::VideoDecoder decoder;
    EXPECT_FALSE(decoder.decode(delta->bytes, false, 160, 120));
    EXPECT_TRUE(decoder.awaitsKeyframe());
}

TEST(VideoStream, KeyframeOnRequestAndWhenTheSizeChanges) {
    VideoStream stream;
    auto a = stream.encode(syntheticFrame(128, 96, 0), 128, 96);
    ASSERT_TRUE(a) << a.message();
    EXPECT_TRUE(a->keyframe);
    EXPECT_EQ(stream.codecName(), "libx264");  // no NVENC on this machine's GPU (none)
    auto b = stream.encode(syntheticFrame(128, 96, 1), 128, 96);
    ASSERT_TRUE(b);
    EXPECT_FALSE(b->keyframe);
    stream.requestKeyframe();
    auto c = stream.encode(syntheticFrame(128, 96, 2), 128, 96);
    ASSERT_TRUE(c);
    EXPECT_TRUE(c->keyframe);
    auto d = stream.encode(syntheticFrame(64, 48, 3), 64, 48);
    ASSERT_TRUE(d);
    EXPECT_TRUE(d->keyframe);
    EXPECT_FALSE(stream.encode(std::vector<std::uint8_t>(10), 64, 48));
}

// video_keyframe_interval reaches the encoder: an IDR every N frames unasked.
TEST(VideoEncoder, KeyframeIntervalFromTheSettings) {
    VideoSettings settings;
    settings.keyframeInterval = 4;
    auto encoder = VideoEncoder::open(96, 64, settings);
    ASSERT_TRUE(encoder) << encoder.message();
    std::vector<int> keyframes;
    for (int t = 0; t < 10; ++t) {
        auto packet = (*encoder)->encode(syntheticFrame(96, 64, t), false);
        ASSERT_TRUE(packet) << packet.message();
        if (packet->keyframe) keyframes.push_back(t);
    }
    EXPECT_EQ(keyframes, (std::vector<int>{0, 4, 8}));
}

// video_bitrate_kbps makes libx264 aim at an average: a low target gives
// smaller frames than a high one on the same pictures (CRF would ignore it).
TEST(VideoEncoder, TargetBitrateFromTheSettings) {
    auto streamBytes = [](int kbps) {
        VideoSettings settings;
        settings.bitrateKbps = kbps;
        settings.maxBitrateKbps = 20000;
        auto encoder = VideoEncoder::open(320, 240, settings);
        EXPECT_TRUE(encoder) << encoder.message();
        std::size_t bytes = 0;
        for (int t = 0; t < 20 && encoder; ++t) {
            auto packet = (*encoder)->encode(syntheticFrame(320, 240, t), false);
            EXPECT_TRUE(packet);
            if (packet && t > 0) bytes += packet->bytes.size();  // deltas, after the IDR
        }
        return bytes;
    };
    const std::size_t low = streamBytes(150);
    const std::size_t high = streamBytes(15000);
    EXPECT_LT(2 * low, high) << "150 kbit/s " << low << " bytes, 15 Mbit/s " << high;
}

TEST(VideoStream, EncodeTimeAtTheBenchSize) {
    // Not a speed test (docs/streaming.md has the bench): the stream must
    // keep up with interactive frames at 1070x859 without failing.
    VideoStream stream;
    for (int t = 0; t < 5; ++t) {
        auto p = stream.encode(syntheticFrame(1070, 859, t), 1070, 859);
        ASSERT_TRUE(p) << p.message();
        EXPECT_EQ(p->keyframe, t == 0);
    }
}

// A session's jobs on the shared pool: never two at once, always in the
// order submitted, whatever other sessions do (a video stream depends on it).
TEST(EncoderPool, RunsOneSessionsJobsOneAtATimeInOrder) {
    EncoderPool pool(4);
    std::mutex mutex;
    std::vector<int> order;
    std::atomic<int> running{0};
    std::atomic<bool> overlapped{false};
    for (int i = 0; i < 40; ++i) {
        pool.submit(7, i % 3, [&, i](FrameEncoder&) {
            if (running.fetch_add(1) != 0) overlapped = true;
            std::this_thread::sleep_for(std::chrono::microseconds(200));
            {
                std::lock_guard lock(mutex);
                order.push_back(i);
            }
            running.fetch_sub(1);
        });
        pool.submit(100 + static_cast<std::uint64_t>(i), 0, [](FrameEncoder&) {});
    }
    pool.stop();
    EXPECT_FALSE(overlapped);
    ASSERT_EQ(order.size(), 40u);
    for (int i = 0; i < 40; ++i) EXPECT_EQ(order[static_cast<std::size_t>(i)], i);
}

}  // namespace
}  // namespace obscura
