// Chunked dataset upload (PROTOCOL.md "Upload"): SHA-256 of the file,
// upload_begin, in-order OBSU binary chunks of at most
// min(max_chunk_bytes, max_upload_chunk_bytes), upload_end, then
// upload_complete with the new catalog entry. Sending is paced by the
// socket's buffer and the server's input rate limit.

import {buildUploadChunk, DEFAULT_LIMITS, messages} from './protocol.js';
import {sha256Hex} from './sha256.js';

const MAX_BUFFERED = 4 << 20;
const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

export class Uploader {
    constructor(connection) {
        this.connection = connection;
        this.active = null;
    }

    // Resolves with the new dataset entry; onProgress(fraction, text).
    async upload(file, name, onProgress) {
        if (this.active) throw new Error('an upload is already running');
        const c = this.connection;
        const limits = {...DEFAULT_LIMITS, ...(c.welcome?.capabilities?.limits || {})};
        if (file.size < 1) throw new Error('the file is empty');
        if (file.size > limits.max_upload_bytes)
            throw new Error(`the file is ${file.size} bytes, over the server's limit of ${
                limits.max_upload_bytes}`);
        this.active = {seqs: new Set()};
        // A refused chunk is answered while later chunks are on their way.
        const onRefusal = (e) => {
            const m = e.detail.message;
            if (m.type === 'error' && this.active?.seqs.has(m.seq))
                this.active.failed ||= errorOf(m);
        };
        c.addEventListener('message', onRefusal);
        try {
            onProgress(0, 'hashing');
            const sha256 = await sha256Hex(file, (f) => onProgress(f * 0.1, 'hashing'));
            const begin = c.send(messages.uploadBegin(name, file.name, file.size, sha256));
            if (!begin) throw new Error('not connected');
            const accepted = await this.reply(begin, 'upload_accepted');
            const uploadId = accepted.upload_id;
            const chunk = Math.max(
                1,
                Math.min(
                    accepted.max_chunk_bytes || limits.max_upload_chunk_bytes,
                    limits.max_upload_chunk_bytes));
            // Stay well under the input rate (acks share it).
            const minGapMs = 1000 / Math.max(1, (limits.max_input_rate || 240) / 3);
            for (let offset = 0; offset < file.size; offset += chunk) {
                if (this.active.failed) throw this.active.failed;
                const data = new Uint8Array(await file.slice(offset, offset + chunk).arrayBuffer());
                while (c.bufferedAmount > MAX_BUFFERED) await sleep(10);
                const seq = c.sendBinary((s) => buildUploadChunk(s, uploadId, offset, data));
                if (!seq) throw new Error('connection lost during the upload');
                this.active.seqs.add(seq);
                onProgress(0.1 + 0.85 * ((offset + data.length) / file.size), 'uploading');
                await sleep(minGapMs);
            }
            if (this.active.failed) throw this.active.failed;
            const end = c.send(messages.uploadEnd(uploadId));
            const complete = await this.reply(
                end, 'upload_complete',
                (p) => onProgress(0.95 + 0.05 * p.fraction, p.message || 'verifying'));
            onProgress(1, 'done');
            return complete.dataset;
        } finally {
            c.removeEventListener('message', onRefusal);
            this.active = null;
        }
    }

    // Waits for the reply of type `type` to `seq`, or its error.
    reply(seq, type, onTask) {
        const c = this.connection;
        this.active.seqs.add(seq);
        return new Promise((resolve, reject) => {
            const cleanup = () => {
                c.removeEventListener('message', onMessage);
                c.removeEventListener('closed', onClosed);
            };
            const onMessage = (e) => {
                const m = e.detail.message;
                if (m.type === 'error' && this.active?.seqs.has(m.seq)) {
                    cleanup();
                    reject(errorOf(m));
                } else if (m.type === 'progress' && m.seq === seq) {
                    onTask?.(m);
                } else if (m.type === type && m.seq === seq) {
                    cleanup();
                    resolve(m);
                }
            };
            const onClosed = () => {
                cleanup();
                reject(new Error('connection lost during the upload'));
            };
            c.addEventListener('message', onMessage);
            c.addEventListener('closed', onClosed);
        });
    }
}

function errorOf(m) {
    return new Error(`${m.code}: ${m.message || ''}${m.field ? ` (field ${m.field})` : ''}`);
}
