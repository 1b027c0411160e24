#include "ScriptRunner.h"

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <optional>
#include <thread>

#include "FrameImage.h"
#include "OrbitCamera.h"
#include "StreamDecoder.h"
#include "obscura/client/Client.h"
#include "obscura/client/WholeNumber.h"
#include "obscura/protocol/ParameterValidation.h"

namespace obscura::native {
namespace {

namespace p = protocol;
using Clock = std::chrono::steady_clock;

double number(const std::string& word) {
    double value = 0.0;
    std::from_chars(word.data(), word.data() + word.size(), value);  // checked by parseScript
    return value;
}

std::uint32_t count(const std::string& word) {
    return client::wholeNumberU32(number(word));
}

// "steps=64", "shadows=true", "tint=[1,0.5,0]", "mode=fast" (bare strings
// are enum choices).
nlohmann::json parameterValue(const std::string& text) {
    auto parsed = nlohmann::json::parse(text, nullptr, false);
    if (parsed.is_discarded()) return text;
    return parsed;
}

class ScriptRunner {
  public:
    explicit ScriptRunner(ScriptOptions options)
        : mOptions(std::move(options)), mTimeout(std::chrono::seconds(mOptions.timeoutSeconds)) {}

    int run(const std::vector<ScriptCommand>& commands) {
        for (const ScriptCommand& command : commands) {
            std::printf("[script %d] %s", command.line, command.verb.c_str());
            for (const auto& a : command.args) std::printf(" %s", a.c_str());
            std::printf("\n");
            std::fflush(stdout);
            if (!execute(command) || !mFailure.empty()) {
                std::fprintf(stderr, "obscura-client: script line %d (%s): %s\n", command.line,
                             command.verb.c_str(), mFailure.c_str());
                return 1;
            }
        }
        if (mClient) {
            mClient->send(p::ClientBye{0, "script done"});
            mClient->waitMessage("bye", std::chrono::seconds(2));
        }
        return 0;
    }

  private:
    bool fail(std::string why) {
        mFailure = std::move(why);
        return false;
    }

    bool ensureConnected() {
        if (mClient) return true;
        mClient = std::make_unique<client::Client>();
        auto connected = mClient->connect(mOptions.host, mOptions.port, "/ws");
        if (!connected)
            return fail("cannot connect to " + mOptions.host + ":" + std::to_string(mOptions.port) +
                        ": " + connected.error());
        p::Hello hello;
        hello.client = "obscura-client (headless)";
        hello.encodings = decodableEncodings();
        auto welcome = mClient->handshake(hello, mTimeout);
        if (!welcome) return fail("handshake refused: " + welcome.error().message);
        mWelcome = *welcome;
        return true;
    }

    std::uint32_t sendInput(p::ClientMessage message) {
        mLastInputSeq = mClient->send(std::move(message));
        return mLastInputSeq;
    }

    // Handles one item from the server; false on a server error.
    bool handle(client::Incoming item) {
        if (auto* frame = std::get_if<client::ReceivedFrame>(&item)) {
            mClient->send(client::ackOf(*frame));
            // Every frame, in order: an h264 frame decodes only after its
            // predecessors. A failure surfaces if the frame is saved.
            mLastImage = mDecoder.decode(frame->header, frame->payload);
            if (mDecoder.takeKeyframeRequest()) mClient->send(p::RequestKeyframe{});
            mLastFrame = std::move(*frame);
            return true;
        }
        if (auto* error = std::get_if<p::DecodeError>(&item))
            return fail("undecodable server message: " + error->message);
        auto& message = std::get<p::ServerMessage>(item);
        if (auto* error = std::get_if<p::ErrorMessage>(&message))
            return fail("server error " + std::string(p::toString(error->code)) +
                        (error->field.empty() ? "" : " (" + error->field + ")") + ": " +
                        error->message);
        if (auto* stats = std::get_if<p::Stats>(&message)) mStats = *stats;
        if (auto* opened = std::get_if<p::DatasetOpened>(&message)) mDataset = opened->dataset;
        if (auto* presets = std::get_if<p::Presets>(&message)) mPresets = presets->presets;
        if (auto* bye = std::get_if<p::ServerBye>(&message))
            return fail("server said bye: " + bye->reason);
        return true;
    }

    // The server's preset of that name (list_presets, asked once); null
    // after failing with the names it offers.
    const p::TfPreset* findPreset(const std::string& name) {
        if (!mPresets) {
            mClient->send(p::ListPresets{});
            if (!pumpUntil([&] { return mPresets.has_value(); }, "the server's presets"))
                return nullptr;
        }
        std::string names;
        for (const p::TfPreset& preset : *mPresets) {
            if (preset.name == name) return &preset;
            names += (names.empty() ? "" : ", ") + preset.name;
        }
        fail("unknown TF preset '" + name + "'; the server offers: " + names);
        return nullptr;
    }

    // Processes input until `done` holds, the deadline passes or an error.
    template <typename Done>
    bool pumpUntil(Done done, const std::string& what) {
        return pumpUntil(done, what, mTimeout);
    }
    template <typename Done>
    bool pumpUntil(Done done, const std::string& what, std::chrono::milliseconds timeout) {
        const auto deadline = Clock::now() + timeout;
        while (!done()) {
            if (mClient->closed()) return fail("connection closed: " + mClient->closeReason());
            const auto left =
                std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
            if (left.count() <= 0) return fail("timed out waiting for " + what);
            auto item = mClient->receive(std::min(left, std::chrono::milliseconds(100)));
            if (item && !handle(std::move(*item))) return false;
        }
        return true;
    }

    bool sendCamera() {
        sendInput(mCamera.toMessage());
        return true;
    }

    bool execute(const ScriptCommand& c) {
        const auto& a = c.args;
        if (c.verb == "connect") {
            mOptions.host = a[0];
            mOptions.port = static_cast<std::uint16_t>(number(a[1]));
            mClient.reset();
            return ensureConnected();
        }
        if (c.verb == "sleep") {
            std::this_thread::sleep_for(std::chrono::milliseconds(static_cast<int>(number(a[0]))));
            return true;
        }
        if (!ensureConnected()) return false;
        if (c.verb == "open") {
            mDataset.reset();
            mClient->send(p::OpenDataset{0, a[0]});
            if (!pumpUntil([&] { return mDataset.has_value(); }, "dataset_opened")) return false;
            // The server resets the camera to its home view on open; so do we.
            const auto projection = mCamera.projection;
            const double fov = mCamera.fov;
            mCamera = OrbitCamera::home(*mDataset);
            mCamera.projection = projection;
            mCamera.fov = fov;
            return sendCamera();
        }
        if (c.verb == "viewport") {
            sendInput(p::SetViewport{0, count(a[0]), count(a[1])});
            return true;
        }
        if (c.verb == "camera") {
            if (a[0] == "home") {
                mCamera.reset();
            } else {
                p::Orbit orbit{number(a[0]), number(a[1]), number(a[2]), {0.0, 0.0, 0.0}};
                if (a.size() == 6) orbit.target = {number(a[3]), number(a[4]), number(a[5])};
                mCamera.setOrbit(orbit);
            }
            return sendCamera();
        }
        if (c.verb == "orbit" || c.verb == "pan" || c.verb == "zoom") {
            CameraMotion motion;
            if (c.verb == "orbit") {
                motion.azimuthDegrees = number(a[0]);
                motion.elevationDegrees = number(a[1]);
            } else if (c.verb == "pan") {
                motion.panRight = number(a[0]);
                motion.panUp = number(a[1]);
            } else {
                if (number(a[0]) <= 0.0) return fail("zoom factor must be positive");
                motion.zoomIn = std::log(number(a[0]));
            }
            mCamera.apply(motion);
            return sendCamera();
        }
        if (c.verb == "projection") {
            auto projection = p::enumFromString<p::Projection>(a[0]);
            if (!projection) return fail("projection is perspective or orthographic");
            mCamera.projection = *projection;
            return sendCamera();
        }
        if (c.verb == "method") {
            p::SetMethod method;
            method.name = a[0];
            for (std::size_t i = 1; i < a.size(); ++i) {
                const auto eq = a[i].find('=');
                method.parameters[a[i].substr(0, eq)] = parameterValue(a[i].substr(eq + 1));
            }
            // The same check the server applies, before anything is sent.
            auto valid = p::validateSetMethod(mWelcome.capabilities.methods, method);
            if (!valid)
                return fail("method refused: " + valid.error().message + " (" +
                            valid.error().field + ")");
            sendInput(method);
            return true;
        }
        if (c.verb == "tf") {
            const p::TfPreset* preset = findPreset(a[0]);
            if (preset == nullptr) return false;
            sendInput(p::SetTransferFunction{0, preset->domain, preset->points});
            return true;
        }
        if (c.verb == "light") {
            p::SetLight light;
            light.direction = {number(a[0]), number(a[1]), number(a[2])};
            if (a.size() == 4) light.intensity = number(a[3]);
            sendInput(light);
            return true;
        }
        if (c.verb == "quality") return applyQuality(a);
        if (c.verb == "wait_final") {
            const auto timeout =
                a.empty() ? mTimeout
                          : std::chrono::milliseconds(static_cast<long>(number(a[0]) * 1000.0));
            return pumpUntil(
                [&] {
                    return mLastFrame && (mLastFrame->header.flags & p::FRAME_FINAL) &&
                           mLastFrame->header.inputSeq >= mLastInputSeq;
                },
                "a final frame reflecting seq " + std::to_string(mLastInputSeq), timeout);
        }
        if (c.verb == "wait_frame") {
            const auto timeout =
                a.empty() ? mTimeout
                          : std::chrono::milliseconds(static_cast<long>(number(a[0]) * 1000.0));
            return pumpUntil(
                [&] { return mLastFrame && mLastFrame->header.inputSeq >= mLastInputSeq; },
                "a frame reflecting seq " + std::to_string(mLastInputSeq), timeout);
        }
        if (c.verb == "save") {
            if (!mLastFrame) return fail("no frame received yet (use wait_final first)");
            return saveFrame(*mLastFrame, a[0]);
        }
        if (c.verb == "screenshot") {
            const std::uint32_t seq = mClient->send(p::Screenshot{});
            mLastFrame.reset();
            if (!pumpUntil(
                    [&] {
                        return mLastFrame && (mLastFrame->header.flags & p::FRAME_SCREENSHOT) &&
                               mLastFrame->header.inputSeq >= seq;
                    },
                    "the screenshot"))
                return false;
            return saveFrame(*mLastFrame, a[0]);
        }
        if (c.verb == "stats") {
            mStats.reset();
            mClient->send(p::GetStats{});
            if (!pumpUntil([&] { return mStats.has_value(); }, "stats")) return false;
            std::printf(
                "stats: fps %.1f, frames rendered %llu sent %llu dropped %llu, render %.2f ms, "
                "encode %.2f ms, keyframes asked %llu\n",
                mStats->fps, static_cast<unsigned long long>(mStats->framesRendered),
                static_cast<unsigned long long>(mStats->framesSent),
                static_cast<unsigned long long>(mStats->framesDropped), mStats->renderUs / 1000.0,
                mStats->encodeUs / 1000.0,
                static_cast<unsigned long long>(mDecoder.keyframeRequests()));
            return true;
        }
        return fail("command not implemented");
    }

    bool applyQuality(const std::vector<std::string>& args) {
        for (const std::string& arg : args) {
            const auto eq = arg.find('=');
            const std::string key = arg.substr(0, eq);
            const std::string value = arg.substr(eq + 1);
            if (key == "encoding") {
                auto encoding = p::enumFromString<p::Encoding>(value);
                if (!encoding) return fail("encoding is jpeg, png, raw or h264");
                mQuality.encoding = usableEncoding(*encoding, mWelcome.capabilities.encodings);
                if (mQuality.encoding != *encoding)
                    std::printf("%s is not possible here, using %s\n", value.c_str(),
                                std::string(p::toString(mQuality.encoding)).c_str());
            } else if (key == "jpeg_quality") {
                mQuality.jpegQuality = count(value);
            } else if (key == "interactive_scale") {
                mQuality.interactiveScale = number(value);
            } else if (key == "still_quality") {
                mQuality.stillQuality = number(value);
            } else if (key == "still_passes") {
                mQuality.stillPasses = count(value);
            } else {
                return fail("unknown quality key '" + key + "'");
            }
        }
        sendInput(mQuality);
        return true;
    }

    bool saveFrame(const client::ReceivedFrame& frame, const std::string& path) {
        if (!mLastImage) return fail("no frame decoded yet");
        const auto& decoded = *mLastImage;
        if (!decoded) return fail(decoded.error());
        if (!decoded->has_value())
            return fail("frame " + std::to_string(frame.header.frameId) +
                        " was skipped: the h264 stream waits for a keyframe");
        auto written = writePng(path, **decoded);
        if (!written) return fail(written.error());
        const bool keyframe = frame.header.flags & p::FRAME_KEYFRAME;
        std::printf("saved frame %u (%ux%u, %s%s%s, decoded by %s in %.2f ms) to %s\n",
                    frame.header.frameId, frame.header.width, frame.header.height,
                    std::string(p::toString(frame.header.encoding)).c_str(),
                    (frame.header.flags & p::FRAME_CHECKSUM) ? ", checksum verified" : "",
                    keyframe ? ", keyframe" : "", mDecoder.lastCodec().c_str(),
                    mDecoder.lastDecodeMs(), path.c_str());
        return true;
    }

    ScriptOptions mOptions;
    std::chrono::milliseconds mTimeout;
    std::unique_ptr<client::Client> mClient;
    p::Welcome mWelcome;
    std::optional<p::DatasetInfo> mDataset;
    std::optional<std::vector<p::TfPreset>> mPresets;
    std::optional<client::ReceivedFrame> mLastFrame;
    // mLastFrame's picture (empty: skipped until a keyframe), or why not.
    std::optional<p::Expected<std::optional<RgbaImage>, std::string>> mLastImage;
    StreamDecoder mDecoder;
    std::optional<p::Stats> mStats;
    OrbitCamera mCamera;
    p::SetQuality mQuality;
    std::uint32_t mLastInputSeq = 0;
    std::string mFailure;
};

}  // namespace

int runScript(const std::vector<ScriptCommand>& commands, const ScriptOptions& options) {
    ScriptRunner runner(options);
    return runner.run(commands);
}

}  // namespace obscura::native
