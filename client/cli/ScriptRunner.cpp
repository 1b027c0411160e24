#include "ScriptRunner.h"

#include <chrono>
#include <fstream>
#include <functional>
#include <iomanip>
#include <ostream>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "obscura/client/WholeNumber.h"
#include "obscura/protocol/ServerCodec.h"

namespace obscura::cli {

namespace p = protocol;
using Clock = std::chrono::steady_clock;
using namespace std::chrono_literals;

namespace {

constexpr auto REPLY_TIMEOUT = 60s;

double msSince(Clock::time_point start) {
    return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

std::vector<std::string> split(const std::string& line) {
    std::istringstream in(line);
    std::vector<std::string> words;
    for (std::string w; in >> w;) words.push_back(w);
    return words;
}

bool toDouble(const std::string& s, double& out) {
    try {
        std::size_t used = 0;
        out = std::stod(s, &used);
        return used == s.size();
    } catch (const std::exception&) {
        return false;
    }
}

bool toInt(const std::string& s, long long& out) {
    try {
        std::size_t used = 0;
        out = std::stoll(s, &used);
        return used == s.size();
    } catch (const std::exception&) {
        return false;
    }
}

// k=v with v read as JSON when it parses (numbers, true/false), else a string.
nlohmann::json valueOf(const std::string& text) {
    auto parsed = nlohmann::json::parse(text, nullptr, false);
    if (!parsed.is_discarded()) return parsed;
    return text;
}

const char* extensionOf(p::Encoding e) {
    switch (e) {
        case p::Encoding::Jpeg:
            return ".jpg";
        case p::Encoding::Png:
            return ".png";
        case p::Encoding::Raw:
            return ".rgba";
        case p::Encoding::H264:
            return ".h264";  // one Annex-B access unit
    }
    return ".bin";
}

// Waits for the reply of type Reply to input `seq`, or the error refusing
// it; everything else goes to `other`.
template <typename Reply>
std::optional<Reply> awaitReply(client::Client& c, std::uint32_t seq,
                                std::optional<p::ErrorMessage>& error,
                                const std::function<void(const client::Incoming&)>& other) {
    const auto deadline = Clock::now() + REPLY_TIMEOUT;
    while (Clock::now() < deadline && !c.closed()) {
        auto item = c.receive(100ms);
        if (!item) continue;
        if (const auto* m = std::get_if<p::ServerMessage>(&*item)) {
            if (const auto* r = std::get_if<Reply>(m); r && r->seq == seq) return *r;
            if (const auto* e = std::get_if<p::ErrorMessage>(m); e && e->seq == seq) {
                error = *e;
                return std::nullopt;
            }
        }
        other(*item);
    }
    return std::nullopt;
}

}  // namespace

ScriptRunner::ScriptRunner(client::Client& client, std::filesystem::path outDir, std::ostream& log)
    : mClient(client), mOutDir(std::move(outDir)), mLog(log) {}

bool ScriptRunner::runFile(const std::filesystem::path& script) {
    std::ifstream in(script);
    if (!in) {
        mLog << "cannot read script " << script << "\n";
        return false;
    }
    int number = 0;
    for (std::string line; std::getline(in, line);)
        if (!runLine(line, ++number)) return false;
    return true;
}

bool ScriptRunner::runLine(const std::string& line, int lineNumber) {
    const auto hash = line.find('#');
    const Words w = split(hash == std::string::npos ? line : line.substr(0, hash));
    if (w.empty()) return true;
    const auto start = Clock::now();
    mLastError.reset();
    bool ok = false;
    const std::string& c = w[0];
    if (c == "open")
        ok = open(w);
    else if (c == "camera")
        ok = camera(w);
    else if (c == "tf")
        ok = transferFunction(w);
    else if (c == "method")
        ok = method(w);
    else if (c == "viewport")
        ok = viewport(w);
    else if (c == "quality")
        ok = quality(w);
    else if (c == "still")
        ok = still(w);
    else if (c == "screenshot")
        ok = screenshot(w);
    else if (c == "wait")
        ok = wait(w);
    else if (c == "pick")
        ok = pick(w);
    else if (c == "stats")
        ok = stats(w);
    else if (c == "sleep")
        ok = sleep(w);
    else
        mLog << "line " << lineNumber << ": unknown command '" << c << "'\n";
    if (!ok) {
        mLog << "line " << lineNumber << ": '" << line << "' failed";
        if (mLastError)
            mLog << ": " << p::toString(mLastError->code) << " " << mLastError->message
                 << (mLastError->field.empty() ? "" : " (field " + mLastError->field + ")");
        mLog << "\n";
        return false;
    }
    mLog << "line " << lineNumber << ": " << c << " " << std::fixed << std::setprecision(1)
         << msSince(start) << " ms\n";
    return true;
}

void ScriptRunner::saveFrame(const client::ReceivedFrame& frame) {
    if (mOutDir.empty()) return;
    std::ostringstream name;
    name << "frame-" << std::setw(5) << std::setfill('0') << frame.header.frameId
         << extensionOf(frame.header.encoding);
    std::ofstream out(mOutDir / name.str(), std::ios::binary);
    out.write(reinterpret_cast<const char*>(frame.payload.data()),
              static_cast<std::streamsize>(frame.payload.size()));
    ++mFramesSaved;
}

void ScriptRunner::handle(const client::Incoming& item) {
    if (const auto* frame = std::get_if<client::ReceivedFrame>(&item)) {
        mClient.send(client::ackOf(*frame));
        saveFrame(*frame);
    } else if (const auto* m = std::get_if<p::ServerMessage>(&item)) {
        if (const auto* e = std::get_if<p::ErrorMessage>(m)) {
            mLastError = *e;
            mLog << "  server error (seq " << (e->seq ? std::to_string(*e->seq) : "-")
                 << "): " << p::toString(e->code) << " " << e->message << "\n";
        }
    } else if (const auto* bad = std::get_if<p::DecodeError>(&item)) {
        mLog << "undecodable server message: " << bad->message << "\n";
    }
}

void ScriptRunner::drain(int ms) {
    const auto deadline = Clock::now() + std::chrono::milliseconds(ms);
    while (true) {
        const auto left =
            std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
        if (left.count() <= 0) return;
        auto item = mClient.receive(left);
        if (item) handle(*item);
        if (mClient.closed()) return;
    }
}

double ScriptRunner::awaitFrame(std::uint32_t seq, std::uint8_t flags, client::ReceivedFrame* out) {
    const auto start = Clock::now();
    const auto deadline = start + REPLY_TIMEOUT;
    while (Clock::now() < deadline && !mClient.closed()) {
        auto item = mClient.receive(100ms);
        if (!item) continue;
        handle(*item);
        if (mLastError && mLastError->seq == seq) return -1.0;
        const auto* frame = std::get_if<client::ReceivedFrame>(&*item);
        if (frame && frame->header.inputSeq >= seq && (frame->header.flags & flags) == flags) {
            if (out) *out = *frame;
            return msSince(start);
        }
    }
    return -1.0;
}

bool ScriptRunner::open(const Words& w) {
    if (w.size() != 2) return false;
    const auto seq = mClient.send(p::OpenDataset{0, w[1]});
    auto reply = awaitReply<p::DatasetOpened>(mClient, seq, mLastError,
                                              [&](const client::Incoming& i) { handle(i); });
    if (!reply) return false;
    const auto& d = reply->dataset;
    mLog << "  opened " << d.id << " " << d.dims[0] << "x" << d.dims[1] << "x" << d.dims[2] << " "
         << d.voxelType << "\n";
    return true;
}

bool ScriptRunner::camera(const Words& w) {
    double az = 0, el = 0, dist = 0;
    if (w.size() != 5 || w[1] != "orbit" || !toDouble(w[2], az) || !toDouble(w[3], el) ||
        !toDouble(w[4], dist))
        return false;
    p::SetCamera camera;
    camera.pose = p::Orbit{az, el, dist, {0.0, 0.0, 0.0}};
    const auto seq = mClient.send(camera);
    const double ms = awaitFrame(seq, 0);
    if (ms < 0) return false;
    mLog << "  first frame after " << std::fixed << std::setprecision(1) << ms << " ms\n";
    return true;
}

bool ScriptRunner::transferFunction(const Words& w) {
    if (w.size() < 2) return false;
    p::SetTransferFunction tf;
    if (w[1] == "points") {
        // tf points V R G B A [V R G B A ...]
        if ((w.size() - 2) % 5 != 0 || w.size() == 2) return false;
        for (std::size_t i = 2; i < w.size(); i += 5) {
            p::TfPoint point;
            if (!toDouble(w[i], point.value)) return false;
            for (int k = 0; k < 4; ++k)
                if (!toDouble(w[i + 1 + static_cast<std::size_t>(k)],
                              point.rgba[static_cast<std::size_t>(k)]))
                    return false;
            tf.points.push_back(point);
        }
    } else if (w.size() == 2) {
        // tf NAME: one of the server's presets (list_presets).
        const p::TfPreset* preset = findPreset(w[1]);
        if (!preset) return false;
        tf.domain = preset->domain;
        tf.points = preset->points;
    } else {
        return false;
    }
    mClient.send(tf);
    return true;
}

const p::TfPreset* ScriptRunner::findPreset(const std::string& name) {
    if (!mPresets) {
        const auto seq = mClient.send(p::ListPresets{});
        auto reply = awaitReply<p::Presets>(mClient, seq, mLastError,
                                            [&](const client::Incoming& i) { handle(i); });
        if (!reply) return nullptr;
        mPresets = std::move(reply->presets);
    }
    std::string names;
    for (const p::TfPreset& preset : *mPresets) {
        if (preset.name == name) return &preset;
        names += (names.empty() ? "" : ", ") + preset.name;
    }
    mLog << "  unknown TF preset '" << name << "'; the server offers: " << names
         << " (or tf points ...)\n";
    return nullptr;
}

bool ScriptRunner::method(const Words& w) {
    if (w.size() < 2) return false;
    p::SetMethod m;
    m.name = w[1];
    for (std::size_t i = 2; i < w.size(); ++i) {
        const auto eq = w[i].find('=');
        if (eq == std::string::npos) return false;
        m.parameters[w[i].substr(0, eq)] = valueOf(w[i].substr(eq + 1));
    }
    mClient.send(m);
    return true;
}

bool ScriptRunner::viewport(const Words& w) {
    long long width = 0, height = 0;
    if (w.size() != 3 || !toInt(w[1], width) || !toInt(w[2], height) || width < 1 || height < 1)
        return false;
    mClient.send(
        p::SetViewport{0, static_cast<std::uint32_t>(width), static_cast<std::uint32_t>(height)});
    return true;
}

bool ScriptRunner::quality(const Words& w) {
    p::SetQuality q;
    for (std::size_t i = 1; i < w.size(); ++i) {
        const auto eq = w[i].find('=');
        if (eq == std::string::npos) return false;
        const std::string key = w[i].substr(0, eq);
        const std::string value = w[i].substr(eq + 1);
        double number = 0;
        if (key == "encoding") {
            auto e = p::enumFromString<p::Encoding>(value);
            if (!e) return false;
            q.encoding = *e;
        } else if (!toDouble(value, number)) {
            return false;
        } else if (key == "interactive_scale") {
            q.interactiveScale = number;
        } else if (key == "still_quality") {
            q.stillQuality = number;
        } else if (key == "still_passes") {
            q.stillPasses = client::wholeNumberU32(number);
        } else if (key == "jpeg_quality") {
            q.jpegQuality = client::wholeNumberU32(number);
        } else {
            return false;
        }
    }
    mClient.send(q);
    return true;
}

bool ScriptRunner::still(const Words& w) {
    if (w.size() != 1) return false;
    const auto seq = mClient.send(p::RequestStill{});
    const double ms = awaitFrame(seq, p::FRAME_FINAL);
    if (ms < 0) return false;
    mLog << "  final frame after " << std::fixed << std::setprecision(1) << ms << " ms\n";
    return true;
}

bool ScriptRunner::screenshot(const Words& w) {
    if (w.size() != 2) return false;
    const auto seq = mClient.send(p::Screenshot{});
    client::ReceivedFrame frame;
    if (awaitFrame(seq, p::FRAME_SCREENSHOT, &frame) < 0) return false;
    std::filesystem::path file = w[1];
    if (file.is_relative() && !mOutDir.empty()) file = mOutDir / file;
    std::ofstream out(file, std::ios::binary);
    out.write(reinterpret_cast<const char*>(frame.payload.data()),
              static_cast<std::streamsize>(frame.payload.size()));
    if (!out) return false;
    mLog << "  wrote " << file.string() << " (" << frame.header.width << "x" << frame.header.height
         << " png, crc32 " << std::hex << frame.header.checksum << std::dec << ")\n";
    return true;
}

bool ScriptRunner::wait(const Words& w) {
    long long ms = 0;
    if (w.size() != 2 || !toInt(w[1], ms) || ms < 0) return false;
    drain(static_cast<int>(ms));
    return !mClient.closed();
}

bool ScriptRunner::pick(const Words& w) {
    long long x = 0, y = 0;
    if (w.size() != 3 || !toInt(w[1], x) || !toInt(w[2], y) || x < 0 || y < 0) return false;
    const auto seq =
        mClient.send(p::Pick{0, static_cast<std::uint32_t>(x), static_cast<std::uint32_t>(y)});
    auto reply = awaitReply<p::PickResult>(mClient, seq, mLastError,
                                           [&](const client::Incoming& i) { handle(i); });
    if (!reply) return false;
    if (!reply->hit) {
        mLog << "  pick " << x << " " << y << ": miss\n";
    } else {
        mLog << "  pick " << x << " " << y << ": position " << reply->position[0] << " "
             << reply->position[1] << " " << reply->position[2] << " voxel " << reply->voxel[0]
             << " " << reply->voxel[1] << " " << reply->voxel[2] << " value " << reply->value
             << "\n";
    }
    return true;
}

bool ScriptRunner::stats(const Words& w) {
    if (w.size() != 1) return false;
    const auto seq = mClient.send(p::GetStats{});
    auto reply = awaitReply<p::Stats>(mClient, seq, mLastError,
                                      [&](const client::Incoming& i) { handle(i); });
    if (!reply) return false;
    mLog << "  " << p::encodeServerMessage(*reply) << "\n";
    return true;
}

bool ScriptRunner::sleep(const Words& w) {
    long long ms = 0;
    if (w.size() != 2 || !toInt(w[1], ms) || ms < 0) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(ms));
    return true;
}

}  // namespace obscura::cli
