// Stats overlay over the canvas: displayed fps, input-to-frame latency
// (send time of the input a frame reflects to the moment it is shown),
// server render and encode ms (frame header), bytes per frame, and dropped
// frames (dropped here after decoding out of order, plus the server's
// frames_dropped counter from get_stats).

import {el} from './dom.js';

const WINDOW_MS = 1000;

export class StatsOverlay {
    constructor(container) {
        this.element = el('pre', {class: 'stats', 'aria-live': 'off', 'aria-label': 'Statistics'});
        container.append(this.element);
        this.shownTimes = [];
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
        setInterval(() => this.render(), 250);
    }

    frameShown(header, latencyMs, shownAt) {
        ++this.framesShown;
        this.shownTimes.push(shownAt);
        while (this.shownTimes.length && this.shownTimes[0] < shownAt - WINDOW_MS)
            this.shownTimes.shift();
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

    serverStats(stats) { this.droppedServer = Number(stats.frames_dropped) || 0; }

    fps() {
        const now = performance.now();
        return this.shownTimes.filter((t) => t >= now - WINDOW_MS).length;
    }

    render() {
        if (this.element.hidden) return;
        const n = (v, d = 1) => (Number.isFinite(v) ? v.toFixed(d) : '–');
        this.element.textContent = [
            `fps      ${this.fps()}`,
            `latency  ${n(this.latencyMs)} ms`,
            `render   ${n(this.renderMs)} ms`,
            `encode   ${n(this.encodeMs)} ms`,
            `bytes    ${
                Number.isFinite(this.bytes) ? (this.bytes / 1024).toFixed(1) + ' KiB' : '–'}`,
            `frame    ${this.frameSize} ${this.encoding} ${this.kind}`,
            `dropped  ${this.droppedLocal} here, ${this.droppedServer} server`,
            `frames   ${this.framesShown}`,
        ].join('\n');
    }

    toggle() {
        this.element.hidden = !this.element.hidden;
        this.render();
    }
}
