// Light widget: the direction is picked on a shaded sphere (the point the
// light comes from; the protocol's direction is the way it travels, the
// opposite), plus kind, space, colour and intensity. The sphere shows the
// front hemisphere; "from behind" flips the pick to the back one.

import {hexToLinear} from './color.js';
import {el, field, section, slider} from './dom.js';

export class LightWidget {
    constructor(container, {onChange}) {
        this.onChange = onChange;
        this.from = [0, 0, 1];  // unit vector towards the light: a headlight
        this.state = {kind: 'directional', space: 'camera', color: '#ffffff', intensity: 1};
        this.build(container);
        this.draw();
    }

    build(container) {
        this.sphere = el('canvas', {
            class: 'light-sphere',
            width: 120,
            height: 120,
            tabindex: 0,
            role: 'img',
            'aria-label': 'Light direction: click or drag on the sphere; arrow keys move it'
        });
        const pick = (e) => {
            const rect = this.sphere.getBoundingClientRect();
            const x = ((e.clientX - rect.left) / rect.width) * 2 - 1;
            const y = 1 - ((e.clientY - rect.top) / rect.height) * 2;
            this.setFromDisc(x, y);
        };
        this.sphere.addEventListener('pointerdown', (e) => {
            this.sphere.setPointerCapture?.(e.pointerId);
            this.dragging = true;
            pick(e);
        });
        this.sphere.addEventListener('pointermove', (e) => this.dragging && pick(e));
        this.sphere.addEventListener('pointerup', () => (this.dragging = false));
        this.sphere.addEventListener('keydown', (e) => {
            const step = 0.08;
            const [x, y] = this.from;
            const moves = {
                ArrowLeft: [-step, 0],
                ArrowRight: [step, 0],
                ArrowUp: [0, step],
                ArrowDown: [0, -step]
            };
            if (!moves[e.key]) return;
            e.preventDefault();
            this.setFromDisc(x + moves[e.key][0], y + moves[e.key][1]);
        });
        this.behind = el('input', {
            type: 'checkbox',
            name: 'light-behind',
            onchange: () => this.setFromDisc(this.from[0], this.from[1])
        });
        this.kind =
            el('select', {name: 'light-kind', onchange: () => this.set({kind: this.kind.value})},
               el('option', {value: 'directional', text: 'Directional'}),
               el('option', {value: 'point', text: 'Point'}));
        this.space =
            el('select', {name: 'light-space', onchange: () => this.set({space: this.space.value})},
               el('option', {value: 'camera', text: 'Camera (headlight)'}),
               el('option', {value: 'world', text: 'World'}));
        this.color = el('input', {
            type: 'color',
            name: 'light-color',
            value: '#ffffff',
            oninput: () => this.set({color: this.color.value})
        });
        this.intensity = slider({
            label: 'Intensity',
            min: 0,
            max: 10,
            step: 0.05,
            value: 1,
            name: 'light-intensity',
            onInput: (v) => this.set({intensity: v})
        });
        this.intensity.number.max = 1000;
        this.readout = el('div', {class: 'hint'});
        container.append(
            section(
                'Light',
                el('div', {class: 'row'}, this.sphere,
                   el('div', {class: 'col'}, field('Kind', this.kind), field('Space', this.space),
                      field('Colour', this.color), field('From behind', this.behind))),
                this.readout, this.intensity.element),
        );
    }

    setFromDisc(x, y) {
        let r2 = x * x + y * y;
        if (r2 > 1) {
            const r = Math.sqrt(r2);
            x /= r;
            y /= r;
            r2 = 1;
        }
        const z = Math.sqrt(Math.max(0, 1 - r2)) * (this.behind.checked ? -1 : 1);
        this.from = [x, y, z];
        this.draw();
        this.onChange();
    }

    set(partial) {
        Object.assign(this.state, partial);
        this.draw();
        this.onChange();
    }

    toMessage() {
        const r = (v) => Math.round(v * 1e4) / 1e4;
        const {kind, space, color, intensity} = this.state;
        const m = {kind, space, color: hexToLinear(color), intensity};
        // A point light sits at three units along the picked direction.
        if (kind === 'point')
            m.position = this.from.map((c) => r(c * 3));
        else
            m.direction = this.from.map((c) => r(-c) || 0);
        if (m.direction && m.direction.every((c) => c === 0)) m.direction = [0, 0, -1];
        return m;
    }

    draw() {
        const ctx = this.sphere.getContext('2d');
        const {width: w, height: h} = this.sphere;
        const R = w / 2 - 4;
        const [lx, ly, lz] = this.from;
        const img = ctx.createImageData(w, h);
        const rgb = this.state.color.match(/[0-9a-f]{2}/gi).map((c) => parseInt(c, 16) / 255);
        for (let py = 0; py < h; ++py) {
            for (let px = 0; px < w; ++px) {
                const x = (px - w / 2) / R;
                const y = (h / 2 - py) / R;
                const r2 = x * x + y * y;
                const o = (py * w + px) * 4;
                if (r2 > 1) continue;
                const z = Math.sqrt(1 - r2);
                const diffuse = Math.max(0, x * lx + y * ly + z * lz);
                const shade = 0.12 + 0.88 * diffuse;
                img.data[o] = 255 * shade * rgb[0];
                img.data[o + 1] = 255 * shade * rgb[1];
                img.data[o + 2] = 255 * shade * rgb[2];
                img.data[o + 3] = 255;
            }
        }
        ctx.putImageData(img, 0, 0);
        // Marker where the light comes from (hollow when it is behind).
        ctx.beginPath();
        ctx.arc(w / 2 + lx * R, h / 2 - ly * R, 5, 0, 2 * Math.PI);
        ctx.strokeStyle = '#4cc2ff';
        ctx.lineWidth = 2;
        ctx.stroke();
        if (lz >= 0) {
            ctx.fillStyle = '#4cc2ff';
            ctx.fill();
        }
        const d = this.toMessage().direction;
        this.readout.textContent = d ?
            `direction [${d.map((c) => c.toFixed(2)).join(', ')}] (${this.state.space} space)` :
            `position [${this.toMessage().position.join(', ')}]`;
    }
}
