#pragma once
// One dataset upload in progress (PROTOCOL.md "Upload"): chunks arrive in
// order and are appended to a file in the upload directory while a SHA-256
// (OpenSSL libcrypto) runs over them; finish() checks size and digest. The
// partial file is removed unless the upload finished.
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include "obscura/protocol/ClientMessages.h"
#include "obscura/protocol/DecodeError.h"
#include "obscura/protocol/Expected.h"

struct evp_md_ctx_st;

namespace obscura {

class UploadReceiver {
  public:
    // Creates `directory` and the file `directory/fileName` in it.
    static protocol::Expected<std::unique_ptr<UploadReceiver>> begin(
        const protocol::UploadBegin& message, std::uint32_t uploadId, std::string datasetId,
        const std::filesystem::path& directory);
    ~UploadReceiver();
    UploadReceiver(const UploadReceiver&) = delete;
    UploadReceiver& operator=(const UploadReceiver&) = delete;

    // The next chunk: must start where the previous one ended and stay
    // within total_size (else bad_value, field offset).
    protocol::Expected<void> append(const protocol::UploadChunk& chunk);
    // All bytes there and the SHA-256 matches (else bad_value, field
    // total_size / sha256): the file is complete and kept.
    protocol::Expected<std::filesystem::path> finish();
    // Removes the file after all (it finished but does not load as a dataset).
    void discard();

    std::uint32_t id() const { return mId; }
    std::uint32_t beginSeq() const { return mBeginSeq; }
    const std::string& datasetId() const { return mDatasetId; }
    std::uint64_t received() const { return mReceived; }
    std::uint64_t total() const { return mTotal; }

  private:
    UploadReceiver() = default;

    std::uint32_t mId = 0;
    std::uint32_t mBeginSeq = 0;
    std::string mDatasetId;
    std::string mExpectedSha256;
    std::uint64_t mTotal = 0;
    std::uint64_t mReceived = 0;
    std::filesystem::path mDirectory;
    std::filesystem::path mPath;
    std::FILE* mFile = nullptr;
    evp_md_ctx_st* mDigest = nullptr;
    bool mKeep = false;
};

// Lowercase hex SHA-256 of bytes (OpenSSL EVP_Digest); for tests and tools.
std::string sha256Hex(const void* data, std::size_t size);

}  // namespace obscura
