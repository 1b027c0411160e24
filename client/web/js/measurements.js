// The measurement tool of the slice views: pick, distance, angle, value,
// sphere or box mode, the points clicked so far, the shapes drawn on the
// slice panes, and the list of results the server measured (`measure` ->
// `measurement`, patient mm and data units). Points are sent as slice-view
// pixels and regions as two of them (sphere: centre and rim; box: two
// corners, PROTOCOL.md "measure"); the server maps them with the view's
// geometry, so the client never computes a millimetre itself.

import {el, field} from './dom.js';
import {messages} from './protocol.js';

const POINTS_OF = {distance: 2, angle: 3, value: 1, sphere: 2, box: 2};
const TOOLS = [
    ['pick', 'Pick (move the other views)'], ['distance', 'Distance'], ['angle', 'Angle'],
    ['value', 'Value'], ['sphere', 'Sphere (centre, rim)'], ['box', 'Box (two corners)']
];
const PENDING_COLOUR = '#ff0';
const DONE_COLOUR = '#7cf27c';

// The measure message of a tool's clicked points (pixels of one view).
export function measureMessage(tool, points, id, boxDepthMm) {
    if (tool === 'sphere')
        return {...messages.measure('region', points, id), region: {shape: 'sphere'}};
    if (tool === 'box') {
        const region = {shape: 'box'};
        if (Number.isFinite(boxDepthMm) && boxDepthMm >= 0) region.depth_mm = boxDepthMm;
        return {...messages.measure('region', points, id), region};
    }
    return messages.measure(tool, points, id);
}

export class MeasurementTool {
    // viewKey(view): a string naming the slice a view shows now; a shape is
    // drawn only while its view still shows the slice it was drawn on.
    constructor(root, connection, {onPending = () => {}, viewKey = () => ''} = {}) {
        this.connection = connection;
        this.onPending = onPending;
        this.viewKey = viewKey;
        this.pending = [];        // [{view, x, y}] of the measurement being clicked
        this.hover = null;        // {view, x, y}: the pointer, for the pending shape
        this.shapes = new Map();  // id -> {tool, points, key, done}
        this.results = [];        // measurement messages, newest last
        this.count = 0;
        this.mode = el('select', {name: 'slice-tool', 'aria-label': 'Slice tool'});
        for (const [value, text] of TOOLS) this.mode.append(el('option', {value}, text));
        this.mode.addEventListener('change', () => this.reset());
        // Empty: the server's default, the view's slab or one voxel when the slab is 0.
        this.depth = el('input', {type: 'number', name: 'slice-box-depth', min: 0, max: 10000,
                                  step: 'any', class: 'num', placeholder: 'slab or 1 voxel'});
        this.list = el('ol', {class: 'measurements', 'aria-label': 'Measurements'});
        root.append(el('label', {}, 'Tool ', this.mode), field('Box depth mm', this.depth),
                    this.list);
        connection.addEventListener('measurement', (e) => this.onResult(e.detail.message));
        // A refused measurement (shown by the page's notices) leaves no shape.
        connection.addEventListener('error', (e) => {
            for (const [id, shape] of this.shapes)
                if (!shape.done && shape.seq === e.detail.message?.seq) this.shapes.delete(id);
            this.onPending();
        });
    }

    // A new dataset: its views show other slices.
    forgetShapes() {
        this.shapes.clear();
        this.reset();
    }

    get tool() { return this.mode.value; }

    reset() {
        this.pending = [];
        this.onPending();
    }

    // A click on a slice view in a measuring mode. A region's second point
    // must be on the view of its first (the shape lies in that view).
    addPoint(point) {
        const need = POINTS_OF[this.tool];
        if (!need) return;
        if (this.pending.length && this.pending[0].view !== point.view) this.pending = [];
        this.pending.push(point);
        if (this.pending.length >= need) {
            const id = `m${++this.count}`;
            const depth = this.depth.value === '' ? NaN : Number(this.depth.value);
            const seq = this.connection.send(measureMessage(this.tool, this.pending, id, depth));
            this.shapes.set(id, {tool: this.tool, points: this.pending, seq,
                                 key: this.viewKey(point.view), done: false});
            this.pending = [];
        }
        this.onPending();
    }

    setHover(point) {
        this.hover = point;
        if (this.pending.length) this.onPending();
    }

    onResult(m) {
        this.results.push(m);
        const shape = this.shapes.get(m.id);
        if (shape) shape.done = true;
        const tool = shape?.tool || m.kind;
        const item = el('li', {'data-kind': m.kind, 'data-tool': tool, 'data-id': m.id || ''},
                        describe(m, tool));
        this.list.append(item);
        this.onPending();
    }

    // Pending and measured shapes of one view on its overlay (sx, sy: canvas
    // pixels per view pixel).
    draw(ctx, view, sx, sy) {
        ctx.save();
        ctx.lineWidth = 1.5;
        const key = this.viewKey(view);
        for (const shape of this.shapes.values()) {
            if (shape.points[0].view !== view || shape.key !== key) continue;
            drawShape(ctx, shape.tool, shape.points, sx, sy, shape.done ? DONE_COLOUR : PENDING_COLOUR);
        }
        const mine = this.pending.filter((p) => p.view === view);
        if (mine.length) {
            const preview = this.hover?.view === view ? [...mine, this.hover] : mine;
            drawShape(ctx, this.tool, preview.slice(0, POINTS_OF[this.tool]), sx, sy, PENDING_COLOUR);
            ctx.fillStyle = PENDING_COLOUR;
            for (const p of mine) ctx.fillRect(p.x * sx - 2, p.y * sy - 2, 4, 4);
        }
        ctx.restore();
    }
}

// A shape from its points as far as they go (a pending one has fewer).
function drawShape(ctx, tool, points, sx, sy, colour) {
    const xy = points.map((p) => [p.x * sx, p.y * sy]);
    ctx.strokeStyle = colour;
    ctx.beginPath();
    if (tool === 'value' || xy.length === 1) {
        const [x, y] = xy[0];
        ctx.moveTo(x - 5, y);
        ctx.lineTo(x + 5, y);
        ctx.moveTo(x, y - 5);
        ctx.lineTo(x, y + 5);
    } else if (tool === 'sphere') {
        // The sphere's section through its centre: a circle (square pixels).
        const [[cx, cy], [rx, ry]] = xy;
        ctx.arc(cx, cy, Math.hypot(rx - cx, ry - cy), 0, 2 * Math.PI);
    } else if (tool === 'box') {
        const [[ax, ay], [bx, by]] = xy;
        ctx.rect(Math.min(ax, bx), Math.min(ay, by), Math.abs(bx - ax), Math.abs(by - ay));
    } else {
        xy.forEach(([x, y], i) => (i ? ctx.lineTo(x, y) : ctx.moveTo(x, y)));
    }
    ctx.stroke();
}

// One line of the list, e.g. "m1 distance 12.34 mm" or
// "m3 sphere mean 51.0 HU, min 51.0, max 51.0, SD 0.0, 123 voxels, 123.0 mm³".
export function describe(m, tool = m.kind) {
    const unit = m.unit ? m.unit : 'data units';
    const num = (v, digits) => (typeof v === 'number' ? v.toFixed(digits) : '?');
    switch (m.kind) {
        case 'distance':
            return `${m.id} distance ${num(m.distance_mm, 2)} mm`;
        case 'angle':
            return `${m.id} angle ${num(m.angle_degrees, 1)}°`;
        case 'value': {
            const voxel = Array.isArray(m.voxel) ? ` at voxel (${m.voxel.join(', ')})` : '';
            return `${m.id} value ${num(m.value, 1)} ${unit}${voxel}`;
        }
        default: {
            const shape = tool === 'box' || tool === 'sphere' ? tool : 'region';
            const volume = `${m.count ?? 0} voxels, ${num(m.volume_mm3, 1)} mm³`;
            if (!m.count) return `${m.id} ${shape} no voxel centre inside, ${volume}`;
            return `${m.id} ${shape} mean ${num(m.mean, 1)} ${unit}, min ${num(m.min, 1)}, max ${
                num(m.max, 1)}, SD ${num(m.stddev, 1)}, ${volume}`;
        }
    }
}
