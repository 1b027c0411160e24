#include "obscura/net/UploadReceiver.h"

#include <openssl/evp.h>

namespace obscura {

namespace {

using protocol::DecodeError;
using protocol::ErrorCode;

DecodeError refusal(ErrorCode code, std::string field, std::string message, std::uint32_t seq) {
    return DecodeError{code, std::move(field), std::move(message), seq};
}

std::string toHex(const unsigned char* bytes, unsigned size) {
    static constexpr char DIGITS[] = "0123456789abcdef";
    std::string out;
    out.reserve(size * 2);
    for (unsigned i = 0; i < size; ++i) {
        out += DIGITS[bytes[i] >> 4];
        out += DIGITS[bytes[i] & 15];
    }
    return out;
}

}  // namespace

std::string sha256Hex(const void* data, std::size_t size) {
    unsigned char digest[EVP_MAX_MD_SIZE];
    unsigned length = 0;
    if (EVP_Digest(data, size, digest, &length, EVP_sha256(), nullptr) != 1) return {};
    return toHex(digest, length);
}

protocol::Expected<std::unique_ptr<UploadReceiver>> UploadReceiver::begin(
    const protocol::UploadBegin& message, std::uint32_t uploadId, std::string datasetId,
    const std::filesystem::path& directory) {
    std::unique_ptr<UploadReceiver> upload(new UploadReceiver);
    upload->mId = uploadId;
    upload->mBeginSeq = message.seq;
    upload->mDatasetId = std::move(datasetId);
    upload->mExpectedSha256 = message.sha256;
    upload->mTotal = message.totalSize;
    upload->mDirectory = directory;
    std::error_code ec;
    std::filesystem::create_directories(directory, ec);
    upload->mPath = directory / message.fileName;
    if (!ec) upload->mFile = std::fopen(upload->mPath.c_str(), "wb");
    if (ec || upload->mFile == nullptr)
        return refusal(ErrorCode::Internal, "", "cannot create the upload file", message.seq);
    upload->mDigest = EVP_MD_CTX_new();
    if (upload->mDigest == nullptr ||
        EVP_DigestInit_ex(upload->mDigest, EVP_sha256(), nullptr) != 1)
        return refusal(ErrorCode::Internal, "", "SHA-256 unavailable", message.seq);
    return upload;
}

UploadReceiver::~UploadReceiver() {
    if (mFile != nullptr) std::fclose(mFile);
    if (mDigest != nullptr) EVP_MD_CTX_free(mDigest);
    if (!mKeep) {
        std::error_code ec;
        std::filesystem::remove_all(mDirectory, ec);
    }
}

protocol::Expected<void> UploadReceiver::append(const protocol::UploadChunk& chunk) {
    if (mFile == nullptr)
        return refusal(ErrorCode::BadState, "upload_id", "upload already ended", chunk.seq);
    if (chunk.offset != mReceived)
        return refusal(ErrorCode::BadValue, "offset",
                       "expected offset " + std::to_string(mReceived) + " (chunks in order)",
                       chunk.seq);
    if (chunk.data.size() > mTotal - mReceived)
        return refusal(ErrorCode::BadValue, "offset", "chunk ends beyond total_size", chunk.seq);
    if (std::fwrite(chunk.data.data(), 1, chunk.data.size(), mFile) != chunk.data.size())
        return refusal(ErrorCode::Internal, "", "cannot write the upload file", chunk.seq);
    EVP_DigestUpdate(mDigest, chunk.data.data(), chunk.data.size());
    mReceived += chunk.data.size();
    return {};
}

protocol::Expected<std::filesystem::path> UploadReceiver::finish() {
    // Called with the seq of upload_end by the session; errors carry none here.
    const bool closed = mFile != nullptr && std::fclose(mFile) == 0;
    mFile = nullptr;
    if (!closed) return refusal(ErrorCode::Internal, "", "cannot write the upload file", 0);
    if (mReceived != mTotal)
        return refusal(
            ErrorCode::BadValue, "total_size",
            "received " + std::to_string(mReceived) + " of " + std::to_string(mTotal) + " bytes",
            0);
    unsigned char digest[EVP_MAX_MD_SIZE];
    unsigned length = 0;
    if (EVP_DigestFinal_ex(mDigest, digest, &length) != 1)
        return refusal(ErrorCode::Internal, "", "SHA-256 failed", 0);
    const std::string actual = toHex(digest, length);
    if (actual != mExpectedSha256)
        return refusal(ErrorCode::BadValue, "sha256",
                       "SHA-256 mismatch: the server computed " + actual, 0);
    mKeep = true;
    return mPath;
}

void UploadReceiver::discard() {
    mKeep = false;
}

}  // namespace obscura
