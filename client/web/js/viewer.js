// The viewer canvas: decodes frames off the main thread (createImageBitmap
// for JPEG/PNG; raw RGBA goes straight into ImageData), draws the newest one
// scaled to the viewport, acknowledges every frame once it is shown or
// dropped (flow control), and shows a status text whenever there is no
// picture to show, so the canvas is never silently blank.

import {FrameFlags, mimeOfEncoding, parseFrame} from './protocol.js';
import {AwaitingKeyframe, VideoStream} from './videoStream.js';

export class Viewer extends EventTarget {
    constructor(canvas, statusElement) {
        super();
        this.canvas = canvas;
        this.status = statusElement;
        this.ctx = canvas.getContext('2d', {alpha: false, willReadFrequently: true});
        this.epoch = 0;        // connection the frame ids belong to
        this.lastShownId = 0;  // frame_id of the picture on the canvas
        this.last = null;      // header of the picture on the canvas
        this.hasPicture = false;
        this.limits = undefined;
        // h264 frames (videoStream.js); onNeedKeyframe sends request_keyframe.
        this.onNeedKeyframe = null;
        this.video = new VideoStream(() => this.onNeedKeyframe?.());
        this.setStatus('Connecting…');
    }

    // Resizing clears a canvas: the old picture is kept, stretched, until
    // the server's frame of the new size arrives.
    setViewportSize(width, height) {
        if (this.canvas.width === width && this.canvas.height === height) return;
        let old = null;
        if (this.hasPicture) {
            old = document.createElement('canvas');
            old.width = this.canvas.width;
            old.height = this.canvas.height;
            old.getContext('2d').drawImage(this.canvas, 0, 0);
        }
        this.canvas.width = width;
        this.canvas.height = height;
        this.ctx.fillStyle = '#000';
        this.ctx.fillRect(0, 0, width, height);
        if (old) this.ctx.drawImage(old, 0, 0, width, height);
    }

    // Status over the canvas; '' hides it (only once a picture is shown).
    setStatus(text, kind = 'info') {
        this.status.textContent = text;
        this.status.dataset.kind = kind;
        this.status.hidden = !text;
    }

    // A new connection numbers its frames from 1 again: forget the old ids
    // (the old picture stays on the canvas until a new one replaces it).
    newSession(epoch) {
        this.epoch = epoch;
        this.lastShownId = 0;
        this.last = null;
        this.video.reset();
    }

    // A frame message from the connection of `epoch`. ack(frameId, heldMs) is
    // called exactly once, unless the connection changed meanwhile.
    async handleFrame(buffer, ack, epoch = this.epoch) {
        const receivedAt = performance.now();
        // The time held here (decode, draw) goes with the ack, so the server
        // does not take a busy browser for a slow link (frame_ack held_ms).
        const ackHeld = (frameId) => ack(frameId, performance.now() - receivedAt);
        let frame;
        try {
            frame = parseFrame(buffer, this.limits);
        } catch (e) {
            this.dispatchEvent(
                new CustomEvent('frameerror', {detail: {message: `bad frame: ${e.message}`}}));
            // The frame id is unknown when the header is bad: acknowledging the
            // newest known one keeps the window open.
            if (buffer.byteLength >= 12) ackHeld(new DataView(buffer).getUint32(8, true));
            return;
        }
        const {header, payload} = frame;
        this.dispatchEvent(new CustomEvent('frameheader', {detail: {header, payload, receivedAt}}));
        let image;
        let decodeMs = NaN;
        try {
            const decodeStart = performance.now();
            image = await this.decode(header, payload);
            decodeMs = performance.now() - decodeStart;
        } catch (e) {
            ackHeld(header.frameId);
            if (e instanceof AwaitingKeyframe) {
                this.dispatchEvent(new CustomEvent('framedropped', {detail: {header}}));
                return;
            }
            this.dispatchEvent(new CustomEvent('frameerror', {
                detail: {
                    message:
                        `cannot decode ${header.encoding} frame ${header.frameId}: ${e.message}`,
                    header
                }
            }));
            return;
        }
        if (epoch !== this.epoch) {
            image.close?.();
            return;  // decoded after a reconnect: its session is gone
        }
        // A newer frame may have been decoded faster (decodes run in parallel).
        if (header.frameId <= this.lastShownId) {
            image.close?.();
            ackHeld(header.frameId);
            this.dispatchEvent(new CustomEvent('framedropped', {detail: {header}}));
            return;
        }
        this.draw(image, header);
        image.close?.();
        this.lastShownId = header.frameId;
        this.last = header;
        this.hasPicture = true;
        this.setStatus('');
        ackHeld(header.frameId);
        this.dispatchEvent(new CustomEvent(
            'frameshown',
            {detail: {header, payload, receivedAt, decodeMs, shownAt: performance.now()}}));
    }

    async decode(header, payload) {
        if (header.encoding === 'h264') return this.video.decode(header, payload);
        if (header.encoding === 'raw') {
            const pixels =
                new Uint8ClampedArray(payload.buffer, payload.byteOffset, payload.byteLength);
            return createImageBitmap(new ImageData(pixels, header.width, header.height));
        }
        const blob = new Blob([payload], {type: mimeOfEncoding(header.encoding)});
        return createImageBitmap(blob);
    }

    // The header's width x height of the image: a video frame's coded
    // picture may be padded beyond it (PROTOCOL.md 5.1).
    draw(image, header) {
        const {width, height} = this.canvas;
        const sw = header.width, sh = header.height;
        // Interactive frames come at interactive_scale: smooth the upscale.
        this.ctx.imageSmoothingEnabled = sw !== width || sh !== height;
        this.ctx.imageSmoothingQuality = 'high';
        this.ctx.drawImage(image, 0, 0, sw, sh, 0, 0, width, height);
    }

    // Whether the picture on the canvas is a final frame reflecting input seq.
    isSettled(seq) {
        return !!this.last && this.last.inputSeq >= seq &&
            (this.last.flags & FrameFlags.FINAL) !== 0;
    }
}
