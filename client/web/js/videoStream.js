// H.264 frames through WebCodecs (PROTOCOL.md section 5.1): each frame is
// one Annex-B access unit, so the decoder is configured without an avcC
// description. Frames must be decoded in arrival order and none skipped; a
// delta frame before the first keyframe, or after a decode error, cannot be
// used: the stream asks for a keyframe (request_keyframe) and drops delta
// frames until it comes. WebCodecs needs a secure context (https or
// localhost); elsewhere h264Supported() is false and the page stays on JPEG.

import {FrameFlags} from './protocol.js';

// High profile, level 4.0: covers libx264's output up to 2048x1024 at 30 Hz.
export const H264_CODEC = 'avc1.640028';
const CONFIG = {codec: H264_CODEC, optimizeForLatency: true};

export async function h264Supported() {
    if (typeof VideoDecoder === 'undefined' || !globalThis.isSecureContext) return false;
    try {
        const result = await VideoDecoder.isConfigSupported(CONFIG);
        return !!result.supported;
    } catch {
        return false;
    }
}

// A frame that cannot be decoded until the next keyframe: not an error.
export class AwaitingKeyframe extends Error {}

export class VideoStream {
    // onNeedKeyframe(): sends request_keyframe; called once per loss.
    constructor(onNeedKeyframe) {
        this.onNeedKeyframe = onNeedKeyframe;
        this.decoder = null;
        this.pending = [];  // {resolve, reject, start}: outputs come in decode order
        this.awaitsKeyframe = true;
        this.asked = false;
        this.decodeMs = NaN;  // of the newest frame
        this.firstWasKeyframe = null;  // of this session's stream (the server starts with one)
        this.decoded = 0;
    }

    // Resolves with a VideoFrame (the caller closes it); its visible part is
    // the header's width x height (the coded picture may be padded).
    decode(header, payload) {
        const key = (header.flags & FrameFlags.KEYFRAME) !== 0;
        if (this.firstWasKeyframe === null) this.firstWasKeyframe = key;
        if (key) this.awaitsKeyframe = false;
        if (this.awaitsKeyframe) {
            this.askForKeyframe();
            return Promise.reject(new AwaitingKeyframe('waiting for a keyframe'));
        }
        if (!this.decoder) this.open();
        return new Promise((resolve, reject) => {
            this.pending.push({resolve, reject, start: performance.now()});
            try {
                this.decoder.decode(new EncodedVideoChunk(
                    {type: key ? 'key' : 'delta', timestamp: header.frameId, data: payload}));
            } catch (e) {
                this.fail(e);
            }
        });
    }

    open() {
        this.asked = false;
        this.decoder = new VideoDecoder({
            output: (frame) => {
                const next = this.pending.shift();
                if (!next) return frame.close();
                this.decodeMs = performance.now() - next.start;
                ++this.decoded;
                next.resolve(frame);
            },
            error: (e) => this.fail(e),
        });
        this.decoder.configure(CONFIG);
    }

    // The decoder is unusable after an error: a new one starts at a keyframe.
    fail(error) {
        const pending = this.pending;
        this.pending = [];
        for (const p of pending) p.reject(error);
        try {
            this.decoder?.close();
        } catch {
            // closed already
        }
        this.decoder = null;
        this.awaitsKeyframe = true;
        this.askForKeyframe();
    }

    askForKeyframe() {
        if (this.asked) return;
        this.asked = true;
        this.onNeedKeyframe?.();
    }

    // A new connection: its stream starts with a keyframe of its own.
    reset() {
        this.fail(new AwaitingKeyframe('new session'));
        this.asked = false;
        this.firstWasKeyframe = null;
    }
}
