// Uploads (PROTOCOL.md "Upload"): upload_begin takes the quota for the
// declared size, chunks are appended in order, upload_end verifies the file
// and loads it on the blocking pool to check it is a volume.
#include <unistd.h>

#include <algorithm>
#include <utility>

#include <spdlog/spdlog.h>
#include <boost/asio/post.hpp>

#include "obscura/protocol/ServerCodec.h"
#include "obscura/session/Session.h"
#include "obscura/util/TaskId.h"

namespace obscura {

namespace net = boost::asio;
using protocol::ErrorCode;

void Session::abandonUpload() {
    mUpload.reset();
    mContext.catalog.releaseUploadBytes(mSessionId, mUploadReserved);
    mUploadReserved = 0;
}

void Session::on(std::uint32_t, const protocol::UploadBegin& m) {
    if (mUpload)
        return sendError(m.seq, ErrorCode::BadState, "an upload is in progress (one at a time)");
    if (!DatasetCatalog::acceptsUploadFileName(m.fileName))
        return sendError(m.seq, ErrorCode::BadValue,
                         "file_name must be a plain file name with a known volume suffix "
                         "(.nrrd, .nii, .nii.gz, .mhd, .mha, .vtk, .vti, .raw, .tif, ...)",
                         "file_name");
    auto id = mContext.catalog.uploadId(m.name, mSessionId);
    if (!id) return sendError(m.seq, ErrorCode::BadValue, id.message(), "name");
    // The quota is taken before a byte is stored, for the declared size.
    const auto& service = mContext.service;
    if (Status quota = mContext.catalog.reserveUploadBytes(mSessionId, m.totalSize,
                                                           service.uploadQuotaSessionBytes,
                                                           service.uploadQuotaTotalBytes);
        !quota)
        return sendError(m.seq, ErrorCode::TooLarge, quota.message(), "total_size");
    const std::uint32_t uploadId = nextTaskId();
    const auto directory = mContext.catalog.uploadDir() /
                           (std::to_string(::getpid()) + "-" + std::to_string(uploadId));
    auto upload = UploadReceiver::begin(m, uploadId, *id, directory);
    if (!upload) {
        mContext.catalog.releaseUploadBytes(mSessionId, m.totalSize);
        return sendMessage(protocol::toErrorMessage(upload.error()));
    }
    mUpload = std::move(*upload);
    mUploadReserved = m.totalSize;
    mUploadProgressStep = 0;
    protocol::UploadAccepted accepted;
    accepted.seq = m.seq;
    accepted.uploadId = uploadId;
    accepted.maxChunkBytes = mContext.limits.maxUploadChunkBytes;
    sendMessage(accepted);
}

void Session::on(std::uint32_t, const protocol::UploadChunk& m) {
    if (!mUpload || mUpload->id() != m.uploadId)
        return sendError(m.seq, ErrorCode::NotFound, "no such upload in progress", "upload_id");
    if (auto ok = mUpload->append(m); !ok) {
        // A broken sequence cannot be resumed: the upload is abandoned.
        abandonUpload();
        return sendMessage(protocol::toErrorMessage(ok.error()));
    }
    // Progress at every tenth of the file, not per chunk.
    const std::uint64_t total = std::max<std::uint64_t>(1, mUpload->total());
    const std::uint64_t step = mUpload->received() * 10 / total;
    if (step <= mUploadProgressStep) return;
    mUploadProgressStep = step;
    protocol::Progress progress;
    progress.seq = m.seq;
    progress.taskId = mUpload->id();
    progress.fraction = static_cast<double>(mUpload->received()) / static_cast<double>(total);
    progress.message = "receiving";
    sendMessage(progress);
}

void Session::on(std::uint32_t, const protocol::UploadEnd& m) {
    if (!mUpload || mUpload->id() != m.uploadId)
        return sendError(m.seq, ErrorCode::NotFound, "no such upload in progress", "upload_id");
    std::shared_ptr<UploadReceiver> upload(std::move(mUpload));
    // From here the reservation belongs to the stored upload, or is given
    // back below when the file does not make a dataset.
    const std::uint64_t reserved = std::exchange(mUploadReserved, 0);
    protocol::Progress verifying;
    verifying.seq = m.seq;
    verifying.taskId = upload->id();
    verifying.fraction = 1.0;
    verifying.message = "verifying";
    sendMessage(verifying);
    auto file = upload->finish();
    if (!file) {
        mContext.catalog.releaseUploadBytes(mSessionId, reserved);
        protocol::DecodeError error = file.error();
        error.seq = m.seq;
        return sendMessage(protocol::toErrorMessage(error));
    }
    // Loading checks that the file is a volume: on the pool, like open_dataset.
    auto self = shared_from_this();
    runBlocking(m.seq, [self, upload, seq = m.seq, path = *file, reserved] {
        auto added =
            self->mContext.catalog.addUpload(upload->datasetId(), path, self->mSessionId, reserved);
        if (!added) {
            upload->discard();
            self->mContext.catalog.releaseUploadBytes(self->mSessionId, reserved);
        }
        net::post(self->mExecutor, [self, upload, seq, added = std::move(added)] {
            if (!added)
                return self->sendError(
                    seq, ErrorCode::BadValue,
                    "the uploaded file is not a readable volume: " + added.message(), "file_name");
            spdlog::info("session {}: uploaded {} ({} bytes)", self->mSessionId,
                         upload->datasetId(), upload->total());
            protocol::UploadComplete complete;
            complete.seq = seq;
            complete.uploadId = upload->id();
            complete.dataset = *added;
            self->sendMessage(complete);
        });
    });
}

}  // namespace obscura
