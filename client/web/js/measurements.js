// The measurement tool of the slice views: pick, distance or angle mode,
// the points clicked so far, and the list of results the server measured
// (`measure` -> `measurement`, patient mm and data units). Points are sent
// as slice-view pixels; the server maps them with the view's geometry, so
// the client never computes a millimetre itself.

import {el} from './dom.js';
import {messages} from './protocol.js';

const POINTS_OF = {distance: 2, angle: 3};

export class MeasurementTool {
    constructor(root, connection, {onPending = () => {}} = {}) {
        this.connection = connection;
        this.onPending = onPending;
        this.pending = [];  // [{view, x, y}] of the measurement being clicked
        this.results = [];  // measurement messages, newest last
        this.count = 0;
        this.mode = el('select', {name: 'slice-tool', 'aria-label': 'Slice tool'});
        for (const [value, text] of
                 [['pick', 'Pick (move the other views)'], ['distance', 'Distance'],
                  ['angle', 'Angle']])
            this.mode.append(el('option', {value}, text));
        this.mode.addEventListener('change', () => this.reset());
        this.list = el('ol', {class: 'measurements', 'aria-label': 'Measurements'});
        root.append(el('label', {}, 'Tool ', this.mode), this.list);
        connection.addEventListener('measurement', (e) => this.onResult(e.detail.message));
    }

    get tool() { return this.mode.value; }

    reset() {
        this.pending = [];
        this.onPending();
    }

    // A click on a slice view in distance or angle mode.
    addPoint(point) {
        const need = POINTS_OF[this.tool];
        if (!need) return;
        this.pending.push(point);
        this.onPending();
        if (this.pending.length < need) return;
        const id = `m${++this.count}`;
        this.connection.send(messages.measure(this.tool, this.pending, id));
        this.pending = [];
    }

    onResult(m) {
        this.results.push(m);
        const item = el('li', {'data-kind': m.kind, 'data-id': m.id || ''}, describe(m));
        this.list.append(item);
        this.onPending();
    }
}

// One line of the list, e.g. "m1 distance 12.34 mm".
export function describe(m) {
    const unit = m.unit ? ` ${m.unit}` : '';
    const num = (v, digits) => (typeof v === 'number' ? v.toFixed(digits) : '?');
    switch (m.kind) {
        case 'distance':
            return `${m.id} distance ${num(m.distance_mm, 2)} mm`;
        case 'angle':
            return `${m.id} angle ${num(m.angle_degrees, 1)}°`;
        case 'value':
            return `${m.id} value ${num(m.value, 1)}${unit}`;
        default:
            return `${m.id} region mean ${num(m.mean, 1)}${unit}, sd ${num(m.stddev, 1)}, ${
                m.count ?? 0} voxels`;
    }
}
