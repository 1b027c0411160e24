// Two options of the 3D view in the top bar (docs/mpr.md sections 10-11):
// "Planes" asks the server to draw the slice views' planes into the 3D
// frames (set_overlays), and "Annotate" makes the screenshot button ask
// for an annotated copy too (screenshot {annotate}). The annotated copy
// comes as a second frame with the screenshot's id and the `annotated`
// flag; it is saved as its own file and never shown or acknowledged (it
// holds no place in the flow-control window). The lossless screenshot
// with the checksum is saved as before (screenshot.js).

import {FrameFlags, messages, parseFrame} from './protocol.js';
import {downloadPng, screenshotFileName} from './screenshot.js';

export class ViewOverlays {
    constructor(before, connection, notices) {
        this.connection = connection;
        this.notices = notices;
        this.planes = this.checkbox(before, 'planes', 'Planes',
                                    'Show the slice views\u2019 planes in the 3D view');
        this.annotateBox = this.checkbox(before, 'annotate', 'Annotate',
                                         'Also save a screenshot with orientation labels, scale and method');
        this.planes.addEventListener('change', () => this.sendPlanes());
        // A new session (reconnect) or dataset starts with the planes off.
        connection.addEventListener('dataset_opened', () => {
            if (this.planes.checked) this.sendPlanes();
        });
    }

    checkbox(before, id, text, title) {
        const label = document.createElement('label');
        label.className = 'topbar-check';
        label.title = title;
        const input = document.createElement('input');
        input.type = 'checkbox';
        input.id = id;
        label.append(input, ` ${text}`);
        before.before(label);
        return input;
    }

    get annotate() { return this.annotateBox.checked; }

    sendPlanes() {
        if (this.connection.isReady) this.connection.send(messages.setOverlays(this.planes.checked));
    }

    // True when the frame was an annotated screenshot copy (and was saved).
    handleFrame(buffer) {
        let parsed;
        try {
            parsed = parseFrame(buffer);
        } catch {
            return false;  // the viewer reports it
        }
        const {header, payload} = parsed;
        if (!(header.flags & FrameFlags.ANNOTATED) || header.viewId !== 0) return false;
        const fileName = screenshotFileName(header, '-annotated');
        downloadPng(payload.slice(), fileName);
        this.notices.note(`Annotated screenshot saved: ${fileName}`);
        return true;
    }
}
