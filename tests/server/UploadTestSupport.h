#pragma once
// A small uploadable volume, an independent SHA-256 and an uploader for
// upload tests.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <openssl/evp.h>

#include "obscura/client/Client.h"
#include "obscura/protocol/UploadChunkFrame.h"

namespace obscura::test {

// A 16^3 uint8 NRRD with attached raw data: a bright ball in a dim box.
inline std::vector<std::uint8_t> tinyNrrd() {
    const std::string header =
        "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 16 16 16\nspacings: 1 1 1\n"
        "encoding: raw\nendian: little\n\n";
    std::vector<std::uint8_t> file(header.begin(), header.end());
    for (int z = 0; z < 16; ++z)
        for (int y = 0; y < 16; ++y)
            for (int x = 0; x < 16; ++x) {
                const int dx = x - 8, dy = y - 8, dz = z - 8;
                file.push_back(dx * dx + dy * dy + dz * dz < 36 ? 220 : 10);
            }
    return file;
}

// Lowercase hex SHA-256, computed independently of the server (libcrypto).
inline std::string sha256Of(const std::vector<std::uint8_t>& bytes) {
    unsigned char digest[EVP_MAX_MD_SIZE];
    unsigned length = 0;
    EXPECT_EQ(EVP_Digest(bytes.data(), bytes.size(), digest, &length, EVP_sha256(), nullptr), 1);
    std::string hex;
    char byte[3];
    for (unsigned i = 0; i < length; ++i) {
        std::snprintf(byte, sizeof byte, "%02x", digest[i]);
        hex += byte;
    }
    return hex;
}

// Sends upload messages with consecutive seqs: the first chunk as JSON,
// the rest as binary upload frames.
struct Uploader {
    client::Client& client;
    std::uint32_t seq;
    explicit Uploader(client::Client& c) : client(c), seq(c.nextSeq()) {}
    std::uint32_t sendJson(protocol::ClientMessage m) {
        std::visit([&](auto& x) { x.seq = seq++; }, m);
        return client.send(std::move(m));
    }
    void sendFile(std::uint32_t uploadId, const std::vector<std::uint8_t>& file,
                  std::size_t chunkBytes) {
        for (std::size_t offset = 0; offset < file.size(); offset += chunkBytes) {
            protocol::UploadChunk chunk;
            chunk.uploadId = uploadId;
            chunk.offset = offset;
            const std::size_t end = std::min(file.size(), offset + chunkBytes);
            chunk.data.assign(file.begin() + static_cast<std::ptrdiff_t>(offset),
                              file.begin() + static_cast<std::ptrdiff_t>(end));
            if (offset == 0) {
                sendJson(chunk);
            } else {
                chunk.seq = seq++;
                client.sendBinary(protocol::encodeUploadChunkFrame(chunk));
            }
        }
    }
};

}  // namespace obscura::test
