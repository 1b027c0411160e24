// Screenshot download: the server's screenshot answer is a lossless PNG
// frame with a checksum; its payload bytes are saved as they came, so the
// file is exactly what the server rendered, at the viewport size.

import {FrameFlags} from './protocol.js';

// The file name of a screenshot taken now: obscura-<time>-<w>x<h><suffix>.png.
export function screenshotFileName(header, suffix = '') {
    const stamp = new Date().toISOString().replace(/[:.]/g, '-');
    return `obscura-${stamp}-${header.width}x${header.height}${suffix}.png`;
}

// Saves PNG bytes as a download named `fileName`.
export function downloadPng(bytes, fileName) {
    const url = URL.createObjectURL(new Blob([bytes], {type: 'image/png'}));
    const a = document.createElement('a');
    a.href = url;
    a.download = fileName;
    document.body.append(a);
    a.click();
    a.remove();
    setTimeout(() => URL.revokeObjectURL(url), 10000);
}

export class Screenshot {
    constructor({request, onSaved, onError}) {
        this.request = request;
        this.onSaved = onSaved;
        this.onError = onError;
        this.pending = false;
        this.last = null;  // {frameId, width, height, checksum, bytes, fileName}
    }

    take() {
        if (!this.request())
            return this.onError('not connected: the screenshot cannot be requested');
        this.pending = true;
    }

    // Returns true when the frame was a screenshot answer (and was saved).
    consume(header, payload) {
        if (!(header.flags & FrameFlags.SCREENSHOT)) return false;
        if (header.encoding !== 'png') {
            this.onError(`screenshot frame is ${header.encoding}, expected png`);
            return true;
        }
        this.pending = false;
        const bytes = payload.slice();
        const fileName = screenshotFileName(header);
        downloadPng(bytes, fileName);
        this.last = {
            frameId: header.frameId,
            width: header.width,
            height: header.height,
            checksum: header.checksum,
            hasChecksum: !!(header.flags & FrameFlags.CHECKSUM),
            size: bytes.byteLength,
            fileName
        };
        this.onSaved(this.last);
        return true;
    }
}
