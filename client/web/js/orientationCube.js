// The 3D view's orientation cube (faces L/R, A/P, S/I) in the bottom-left
// corner and the patient direction of each image edge, from the client's
// own camera and the rotation the server sends with the dataset
// (dataset_opened.patient_to_world, PROTOCOL.md): screen = camera rows
// (right, up, back) x patient_to_world x patient. Drawn on a canvas over the
// view, never into the frames. The math is exported for unit tests.

import {el} from './dom.js';

const SIZE = 96;  // CSS pixels of the cube's canvas
const IDENTITY = [1, 0, 0, 0, 1, 0, 0, 0, 1];

// The six faces: outward normal in patient space (LPS) and label.
export const FACES = [
    {normal: [1, 0, 0], label: 'L', colour: '#c0504d'}, {normal: [-1, 0, 0], label: 'R', colour: '#c0504d'},
    {normal: [0, -1, 0], label: 'A', colour: '#4f81bd'}, {normal: [0, 1, 0], label: 'P', colour: '#4f81bd'},
    {normal: [0, 0, 1], label: 'S', colour: '#9bbb59'}, {normal: [0, 0, -1], label: 'I', colour: '#9bbb59'},
];

// Row-major screen_from_patient: rows are where the screen's right, up and
// towards-the-viewer axes point in patient space.
export function screenFromPatient(basis, patientToWorld = IDENTITY) {
    const rows = [basis.right, basis.up, basis.back];
    const m = [];
    for (const row of rows)
        for (let c = 0; c < 3; ++c)
            m.push(row[0] * patientToWorld[c] + row[1] * patientToWorld[3 + c] +
                   row[2] * patientToWorld[6 + c]);
    return m;
}

export function apply(m, v) {
    return [0, 1, 2].map((r) => m[3 * r] * v[0] + m[3 * r + 1] * v[1] + m[3 * r + 2] * v[2]);
}

// Letters of the patient axes a direction points along, strongest first,
// each axis whose component is at least 0.1 of the unit vector (the rule of
// the slice views' labels, docs/mpr.md section 4).
export function directionLabel(d) {
    const length = Math.hypot(...d);
    if (!(length > 0)) return '';
    const letters = [['L', 'R'], ['P', 'A'], ['S', 'I']];
    return [0, 1, 2]
        .map((i) => ({i, v: d[i] / length}))
        .filter(({v}) => Math.abs(v) >= 0.1)
        .sort((a, b) => Math.abs(b.v) - Math.abs(a.v))
        .map(({i, v}) => letters[i][v > 0 ? 0 : 1])
        .join('');
}

// The face facing the viewer and the labels of the image edges.
export function orientationOf(m) {
    let front = FACES[0];
    let best = -Infinity;
    for (const face of FACES) {
        const z = apply(m, face.normal)[2];
        if (z > best) [best, front] = [z, face];
    }
    const row = (r, s) => [s * m[3 * r], s * m[3 * r + 1], s * m[3 * r + 2]];
    return {
        front: front.label,
        edges: {
            left: directionLabel(row(0, -1)),
            right: directionLabel(row(0, 1)),
            top: directionLabel(row(1, 1)),
            bottom: directionLabel(row(1, -1)),
        },
    };
}

export class OrientationCube {
    constructor(stage, camera, connection) {
        this.camera = camera;
        this.patientToWorld = null;  // null: no dataset (nothing drawn)
        this.canvas = el('canvas', {class: 'orientation-cube', width: SIZE, height: SIZE,
                                    'aria-label': 'Orientation cube'});
        this.labels = {};
        for (const edge of ['left', 'right', 'top', 'bottom']) {
            this.labels[edge] = el('span', {class: `view-label ${edge}`, 'data-edge': edge});
            stage.append(this.labels[edge]);
        }
        stage.append(this.canvas);
        this.last = '';
        connection.addEventListener('dataset_opened', (e) => {
            const r = e.detail.message.patient_to_world;
            this.patientToWorld = Array.isArray(r) && r.length === 9 ? r : IDENTITY;
            this.last = '';
        });
        const tick = () => {
            this.update();
            requestAnimationFrame(tick);
        };
        requestAnimationFrame(tick);
    }

    // Redraws when the camera or the dataset changed (checked each frame:
    // the camera has no change event of its own).
    update() {
        if (!this.patientToWorld) return;
        const basis = this.camera.basis();
        const m = screenFromPatient(basis, this.patientToWorld);
        const key = m.map((v) => v.toFixed(4)).join(',');
        if (key === this.last) return;
        this.last = key;
        const o = orientationOf(m);
        this.canvas.dataset.front = o.front;
        for (const [edge, span] of Object.entries(this.labels)) span.textContent = o.edges[edge];
        this.draw(m);
    }

    draw(m) {
        const dpr = Math.min(2, window.devicePixelRatio || 1);
        if (this.canvas.width !== SIZE * dpr) this.canvas.width = this.canvas.height = SIZE * dpr;
        const ctx = this.canvas.getContext('2d');
        ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
        ctx.clearRect(0, 0, SIZE, SIZE);
        const scale = SIZE * 0.26;
        const toCanvas = (p) => [SIZE / 2 + scale * p[0], SIZE / 2 - scale * p[1]];
        // Faces towards the viewer, far ones first (a cube's visible faces
        // never overlap, but the order keeps edge-on faces underneath).
        const faces = FACES.map((f) => ({...f, n: apply(m, f.normal)}))
                          .filter((f) => f.n[2] > 1e-3)
                          .sort((a, b) => a.n[2] - b.n[2]);
        for (const f of faces) {
            const corners = faceCorners(f.normal).map((c) => toCanvas(apply(m, c)));
            ctx.globalAlpha = 0.35 + 0.5 * f.n[2];
            ctx.fillStyle = f.colour;
            ctx.beginPath();
            corners.forEach(([x, y], i) => (i ? ctx.lineTo(x, y) : ctx.moveTo(x, y)));
            ctx.closePath();
            ctx.fill();
            ctx.globalAlpha = 1;
            ctx.strokeStyle = '#eee';
            ctx.stroke();
            if (f.n[2] < 0.25) continue;  // too oblique for a legible letter
            const [x, y] = toCanvas(f.n);
            ctx.fillStyle = '#fff';
            ctx.font = `bold ${Math.round(10 + 8 * f.n[2])}px sans-serif`;
            ctx.textAlign = 'center';
            ctx.textBaseline = 'middle';
            ctx.fillText(f.label, x, y);
        }
    }
}

// The four corners of the unit cube's face with this outward normal, in order.
function faceCorners(n) {
    const axis = n.findIndex((v) => v !== 0);
    const [u, v] = [0, 1, 2].filter((i) => i !== axis);
    const corner = (a, b) => {
        const p = [0, 0, 0];
        p[axis] = n[axis];
        p[u] = a;
        p[v] = b;
        return p;
    };
    return [corner(-1, -1), corner(1, -1), corner(1, 1), corner(-1, 1)];
}
