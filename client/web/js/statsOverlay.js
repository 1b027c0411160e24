// Stats overlay over the canvas: fps (the rate of frames received), input-to-frame latency
// (send time of the input a frame reflects to the moment it is shown),
// server render and encode ms (frame header), the codec of the frame shown
// with the bit rate of the frames received over the last two seconds (every
// encoding, not only video), the decode time here (the same wall time for
// every codec: WebCodecs for h264, createImageBitmap otherwise), bytes per
// frame, and dropped frames (dropped here after decoding out of order, plus
// the server's frames_dropped counter from get_stats), and the server's
// estimate of the link with what its adaptation chose (session.link).

import {el} from './dom.js';

// fps is measured over the frames of the last WINDOW_MS (at least the last
// two): (n - 1) intervals over their span, so a stream slower than one frame
// a second reads 0.4 fps, not 0, and bursts (an interactive frame and its
// final one) count as they come. It reads 0 once no frame has come for
// IDLE_FACTOR mean intervals and at least IDLE_MS.
const WINDOW_MS = 5000;
const MAX_TIMES = 240;
const IDLE_MS = 2000;
const IDLE_FACTOR = 2;
const BITRATE_WINDOW_MS = 2000;

export function frameRate(times, now) {
    const n = times.length;
    if (n < 2) return 0;
    const span = times[n - 1] - times[0];
    if (!(span > 0)) return 0;
    const mean = span / (n - 1);
    if (now - times[n - 1] > Math.max(IDLE_MS, IDLE_FACTOR * mean)) return 0;
    return (1000 * (n - 1)) / span;
}

// Bits per second of frames [time, bytes] over their span up to `now` (at
// least the last two frames); NaN before two frames or once they stopped.
export function bitRate(frames, now) {
    if (frames.length < 2) return NaN;
    const last = frames.at(-1)[0];
    if (now - last > BITRATE_WINDOW_MS) return NaN;
    const span = Math.max(now, last) - frames[0][0];
    const total = frames.reduce((sum, [, bytes]) => sum + bytes, 0);
    return span > 0 ? (8000 * total) / span : NaN;
}

// What decoded a frame of this encoding on this page.
export function codecName(encoding) {
    if (encoding === 'h264') return 'h264 (WebCodecs)';
    if (encoding === 'raw') return 'raw (ImageData)';
    return encoding ? `${encoding} (createImageBitmap)` : '–';
}

const fixed = (v, d = 1) => (Number.isFinite(v) ? v.toFixed(d) : '–');

// The overlay's lines for get_stats' session.link (none without one): the
// path's round trip, the delivery rate, and the adaptation's level, scale
// and JPEG quality (docs/streaming.md "Adaptation").
export function linkLines(link) {
    if (!link) return [];
    const rate = Number(link.delivery_kbps) / 1000;
    return [
        `link     rtt ${fixed(Number(link.rtt_min_ms))} ms  ${fixed(rate, 2)} Mbit/s`,
        `adapt    level ${Number(link.level) || 0}  scale ${
            fixed(Number(link.scale_factor ?? 1), 2)}  q ${Number(link.jpeg_quality) || '–'}`,
    ];
}

export class StatsOverlay {
    constructor(container) {
        this.element = el('pre', {class: 'stats', 'aria-live': 'off', 'aria-label': 'Statistics'});
        container.append(this.element);
        this.receivedTimes = [];
        this.latencyMs = NaN;
        this.renderMs = NaN;
        this.encodeMs = NaN;
        this.bytes = NaN;
        this.frameSize = '';
        this.droppedLocal = 0;
        this.droppedServer = 0;
        this.framesShown = 0;
        this.encoding = '';
        this.kind = '';
        this.receivedBytes = [];  // [time, payload bytes] of the last BITRATE_WINDOW_MS
        this.decodeMs = NaN;      // of the frame shown
        this.link = null;  // stats.session.link: the server's link estimate
        setInterval(() => this.render(), 250);
    }

    // Every frame that arrives, shown or not (its header parsed).
    frameReceived(receivedAt, payloadBytes = 0) {
        const t = this.receivedTimes;
        t.push(receivedAt);
        while (t.length > MAX_TIMES || (t.length > 2 && t[0] < receivedAt - WINDOW_MS)) t.shift();
        const b = this.receivedBytes;
        b.push([receivedAt, payloadBytes]);
        while (b.length > MAX_TIMES || (b.length > 2 && b[0][0] < receivedAt - BITRATE_WINDOW_MS))
            b.shift();
        this.render();  // at once: a frame still decoding has arrived
    }

    frameShown(header, latencyMs, decodeMs = NaN) {
        ++this.framesShown;
        this.decodeMs = decodeMs;
        if (Number.isFinite(latencyMs)) this.latencyMs = latencyMs;
        this.renderMs = header.renderUs / 1000;
        this.encodeMs = header.encodeUs / 1000;
        this.bytes = header.payloadSize;
        this.frameSize = `${header.width}×${header.height}`;
        this.encoding = header.encoding;
        this.kind = header.flags & 2 ? 'final' : 'interactive';
        this.render();
    }

    frameDropped() { ++this.droppedLocal; }

    serverStats(stats) {
        this.droppedServer = Number(stats.frames_dropped) || 0;
        this.link = (stats.session && stats.session.link) || null;
    }

    fps(now = performance.now()) { return frameRate(this.receivedTimes, now); }

    render() {
        if (this.element.hidden) return;
        const n = (v, d = 1) => (Number.isFinite(v) ? v.toFixed(d) : '–');
        this.element.textContent = [
            `fps      ${n(this.fps())}`,
            `latency  ${n(this.latencyMs)} ms`,
            `render   ${n(this.renderMs)} ms`,
            `encode   ${n(this.encodeMs)} ms`,
            `bytes    ${
                Number.isFinite(this.bytes) ? (this.bytes / 1024).toFixed(1) + ' KiB' : '–'}`,
            `frame    ${this.frameSize} ${this.encoding} ${this.kind}`,
            `codec    ${codecName(this.encoding)}  ${
                n(bitRate(this.receivedBytes, performance.now()) / 1e6, 2)} Mbit/s`,
            `decode   ${n(this.decodeMs)} ms`,
            ...linkLines(this.link),
            `dropped  ${this.droppedLocal} here, ${this.droppedServer} server`,
            `frames   ${this.framesShown}`,
        ].join('\n');
    }

    toggle() {
        this.element.hidden = !this.element.hidden;
        this.render();
    }
}
