// Axial, coronal and sagittal slice views beside the 3D view (PROTOCOL.md
// 4.3): the server renders each on its CPU and streams it with its own
// view_id; this module draws those frames, acknowledges them per view,
// overlays the orientation labels and reference lines of view_state, sends
// window/level and slab edits (set_view), clicks as linked picks, and hosts
// the measurement tool (which draws its shapes on the overlays). No
// geometry is computed here: view_state carries it.

import {el, field} from './dom.js';
import {MeasurementTool} from './measurements.js';
import {FRAME_HEADER_VIEWS_SIZE, messages, mimeOfEncoding, parseFrame} from './protocol.js';

const VIEWS = ['axial', 'coronal', 'sagittal'];
const SIZE = 192;  // pixels of each slice image
const LINE_COLOURS = {axial: '#f5c542', coronal: '#4ec9f5', sagittal: '#f55f9b'};

// The view_id of a slice-view frame, 0 for the 3D view's (48-byte header).
export function frameViewId(buffer) {
    if (!(buffer instanceof ArrayBuffer) || buffer.byteLength < FRAME_HEADER_VIEWS_SIZE) return 0;
    const v = new DataView(buffer);
    return v.getUint16(6, true) >= FRAME_HEADER_VIEWS_SIZE ? v.getUint16(48, true) : 0;
}

export class SliceViews {
    constructor(root, connection, notices) {
        this.root = root;
        this.connection = connection;
        this.notices = notices;
        this.states = new Map();  // view name -> its latest view_state
        this.names = new Map();   // view_id -> view name
        this.panes = new Map();   // view name -> {canvas, overlay, labels, frames}
        this.dataset = null;
        this.buildControls();
        const grid = el('div', {class: 'slice-grid'});
        for (const name of VIEWS) grid.append(this.buildPane(name));
        root.append(grid);
        this.tool = new MeasurementTool(root, connection, {
            onPending: () => this.drawOverlays(),
            viewKey: (view) => this.sliceKey(view),
        });
        connection.addEventListener('welcome', () => this.forget());
        connection.addEventListener('dataset_opened', (e) => this.open(e.detail.message.dataset));
        connection.addEventListener('view_state', (e) => this.onState(e.detail.message));
        connection.addEventListener('view_removed', (e) => this.onRemoved(e.detail.message));
    }

    buildControls() {
        const number = (name, value, step) =>
            el('input', {type: 'number', name, value, step, class: 'num',
                         onchange: () => this.sendViews()});
        this.window = number('slice-window', 400, 'any');
        this.level = number('slice-level', 40, 'any');
        this.slab = number('slice-slab', 0, 'any');
        this.slab.min = 0;
        this.slab.max = 1000;
        this.slabMode = el('select', {name: 'slice-slab-mode', onchange: () => this.sendViews()});
        for (const mode of ['average', 'mip', 'minip']) this.slabMode.append(el('option', {}, mode));
        this.root.append(el('div', {class: 'slice-controls'}, field('Window', this.window),
                            field('Level', this.level), field('Slab mm', this.slab),
                            field('Slab mode', this.slabMode)));
    }

    buildPane(name) {
        const canvas = el('canvas', {width: SIZE, height: SIZE, 'data-view': name,
                                     'aria-label': `${name} slice`});
        const overlay = el('canvas', {width: SIZE, height: SIZE, class: 'slice-overlay'});
        const labels = {};
        const box = el('div', {class: 'slice-pane', 'data-view': name}, canvas, overlay);
        for (const edge of ['left', 'right', 'top', 'bottom']) {
            labels[edge] = el('span', {class: `slice-label ${edge}`, 'data-edge': edge});
            box.append(labels[edge]);
        }
        box.append(el('span', {class: 'slice-name'}, name));
        overlay.addEventListener('click', (e) => this.click(name, e));
        overlay.addEventListener('mousemove', (e) => {
            const p = this.pixelOf(name, e);
            if (p) this.tool.setHover(p);
        });
        this.panes.set(name, {canvas, overlay, labels, box, frames: 0});
        return box;
    }

    // A new socket: its views are new too (ids and frame ids restart).
    forget() {
        this.states.clear();
        this.names.clear();
    }

    open(dataset) {
        this.dataset = dataset || null;
        const range = dataset?.value_range;
        if (Array.isArray(range) && range[1] > range[0]) {
            this.window.value = String(range[1] - range[0]);
            this.level.value = String(0.5 * (range[0] + range[1]));
        }
        this.tool.forgetShapes();
        this.sendViews();
    }

    // One set_view per view; absent geometry keeps each view's slice and pan.
    sendViews() {
        if (!this.dataset || !this.connection.isReady) return;
        const window = Number(this.window.value);
        const slab = Number(this.slab.value);
        for (const name of VIEWS) {
            const view = {view: name, kind: name, width: SIZE, height: SIZE,
                          slab_mm: Number.isFinite(slab) && slab >= 0 ? slab : 0,
                          slab_mode: this.slabMode.value};
            if (Number.isFinite(window) && window > 0) view.window = window;
            if (Number.isFinite(Number(this.level.value))) view.level = Number(this.level.value);
            this.connection.send(messages.setView(view));
        }
    }

    onState(s) {
        this.states.set(s.view, s);
        this.names.set(s.view_id, s.view);
        const pane = this.panes.get(s.view);
        if (!pane) return;
        for (const edge of ['left', 'right', 'top', 'bottom'])
            pane.labels[edge].textContent = s.labels?.[edge] ?? '';
        pane.box.dataset.center = (s.center || []).map((v) => v.toFixed(2)).join(',');
        this.drawOverlays();
    }

    onRemoved(m) {
        const s = this.states.get(m.view);
        if (s) this.names.delete(s.view_id);
        this.states.delete(m.view);
    }

    // True when the frame was a slice view's (drawn and acknowledged here).
    handleFrame(buffer, epoch) {
        const viewId = frameViewId(buffer);
        if (viewId === 0) return false;
        this.draw(buffer, viewId, epoch).catch((e) => this.notices.error(`Slice frame: ${e.message}`));
        return true;
    }

    async draw(buffer, viewId, epoch) {
        const {header, payload} = parseFrame(buffer);
        const name = this.names.get(viewId);
        const pane = name && this.panes.get(name);
        try {
            if (!pane) return;
            const ctx = pane.canvas.getContext('2d');
            pane.canvas.width = header.width;
            pane.canvas.height = header.height;
            if (header.encoding === 'raw') {
                const pixels = new Uint8ClampedArray(payload.slice().buffer);
                ctx.putImageData(new ImageData(pixels, header.width, header.height), 0, 0);
            } else {
                const blob = new Blob([payload], {type: mimeOfEncoding(header.encoding)});
                const bitmap = await createImageBitmap(blob);
                ctx.drawImage(bitmap, 0, 0);
                bitmap.close();
            }
            pane.frames += 1;
            pane.box.dataset.frames = String(pane.frames);
        } finally {
            // Each view has its own window: ack with its view_id, on its socket.
            if (name && epoch === this.connection.epoch)
                this.connection.send(messages.frameAck(header.frameId, viewId));
        }
    }

    // Image pixel of a mouse event on a pane (the canvas may be drawn scaled).
    pixelOf(name, e) {
        const s = this.states.get(name);
        if (!s) return null;
        const rect = e.currentTarget.getBoundingClientRect();
        const x = Math.min(s.width - 1e-3, Math.max(0, (e.clientX - rect.left) * s.width / rect.width));
        const y = Math.min(s.height - 1e-3, Math.max(0, (e.clientY - rect.top) * s.height / rect.height));
        return {view: name, x, y};
    }

    click(name, e) {
        const p = this.pixelOf(name, e);
        if (!p) return;
        if (this.tool.tool === 'pick')
            this.connection.send(messages.pick(Math.floor(p.x), Math.floor(p.y), name));
        else
            this.tool.addPoint(p);
    }

    // The slice a view shows (its plane and zoom): measured shapes stay on
    // the slice they were drawn on and hide when a pick moves the view.
    sliceKey(name) {
        const s = this.states.get(name);
        return s ? JSON.stringify([s.center, s.normal, s.up, s.fov, s.width, s.height]) : '';
    }

    // Reference lines of the other views and the measurement clicks so far:
    // drawn over the image, never into it (frames stay what the server sent).
    drawOverlays() {
        for (const [name, pane] of this.panes) {
            const s = this.states.get(name);
            const ctx = pane.overlay.getContext('2d');
            ctx.clearRect(0, 0, pane.overlay.width, pane.overlay.height);
            if (!s) continue;
            const sx = pane.overlay.width / s.width;
            const sy = pane.overlay.height / s.height;
            for (const line of s.reference_lines || []) {
                ctx.strokeStyle = LINE_COLOURS[line.view] || '#8f8';
                ctx.beginPath();
                ctx.moveTo(line.from[0] * sx, line.from[1] * sy);
                ctx.lineTo(line.to[0] * sx, line.to[1] * sy);
                ctx.stroke();
            }
            this.tool.draw(ctx, name, sx, sy);
        }
    }
}
