// Transfer-function editor: opacity curve with coloured control points over
// the dataset histogram (log counts), a colour strip, presets and
// window/level in data units (Hounsfield units for CT). The presets are the
// server's (list_presets, serverPresets.js). Control points are
// kept at x in [0, 1] across the window; toMessage() turns them into a
// set_tf in the data domain (or normalized when the value range is unknown).
//   click: add a point   drag: move it   double-click or Delete: remove it
//   arrows on a selected point: move it (keyboard access)

import {clamp01, hexToSrgb, mixSrgb, round4, srgbToHex, srgbToLinear} from './color.js';
import {el, field, section, slider} from './dom.js';

const HIT_RADIUS = 8;
const PAD = 6;

export class TfEditor {
    constructor(container, {onChange}) {
        this.onChange = onChange;
        this.range = null;  // dataset [min, max] in data units, null when unknown
        this.window = {lo: 0, hi: 1};
        this.histogram = null;  // {bins, value_range}
        this.isCt = false;
        this.isHu = false;
        this.maxPoints = 256;     // capabilities.limits.max_tf_points
        this.presets = [];        // the server's, editorPresets() form
        this.pendingPreset = '';  // named before the presets arrived
        // Until the server names a preset: a plain ramp, shown as Custom.
        this.points = [{x: 0, color: [0, 0, 0], alpha: 0}, {x: 1, color: [1, 1, 1], alpha: 1}];
        this.selected = -1;
        this.drag = null;
        this.build(container);
    }

    build(container) {
        this.canvas = el('canvas', {
            class: 'tf-canvas',
            width: 300,
            height: 150,
            tabindex: 0,
            role: 'img',
            'aria-label':
                'Transfer function editor: click to add a point, drag to move, double-click or Delete to remove'
        });
        this.canvas.addEventListener('pointerdown', (e) => this.down(e));
        this.canvas.addEventListener('pointermove', (e) => this.move(e));
        this.canvas.addEventListener('pointerup', () => (this.drag = null));
        this.canvas.addEventListener('dblclick', (e) => this.removeAt(e));
        this.canvas.addEventListener('keydown', (e) => this.key(e));

        this.presetSelect = el(
            'select',
            {name: 'tf-preset', onchange: () => this.applyPreset(this.presetSelect.value, true)});
        this.color = el('input', {
            type: 'color',
            name: 'tf-point-color',
            value: '#ffffff',
            oninput: () => this.editSelected({color: hexToSrgb(this.color.value)})
        });
        this.value = el('input', {
            type: 'number',
            name: 'tf-point-value',
            class: 'num',
            step: 'any',
            onchange: () => this.setSelectedValue(Number(this.value.value))
        });
        this.opacity = el('input', {
            type: 'number',
            name: 'tf-point-opacity',
            class: 'num',
            min: 0,
            max: 1,
            step: 0.01,
            onchange: () => this.editSelected({alpha: clamp01(Number(this.opacity.value))})
        });
        this.removeButton = el(
            'button', {type: 'button', text: 'Remove point', onclick: () => this.removeSelected()});
        this.pointPanel =
            el('div', {class: 'row tf-point'}, field('Colour', this.color),
               field('Value', this.value), field('Opacity', this.opacity), this.removeButton);

        this.level = slider({
            label: 'Level',
            min: 0,
            max: 1,
            step: 'any',
            value: 0.5,
            name: 'tf-level',
            onInput: () => this.setWindowFromControls()
        });
        this.width = slider({
            label: 'Width',
            min: 0,
            max: 1,
            step: 'any',
            value: 1,
            name: 'tf-width',
            onInput: () => this.setWindowFromControls()
        });
        this.unit = el('span', {class: 'unit'});
        const fit =
            el('button',
               {type: 'button', text: 'Fit to data range', onclick: () => this.fitWindow(true)});
        this.rangeLabel = el('div', {class: 'hint'});

        container.append(
            section(
                'Transfer function', field('Preset', this.presetSelect), this.canvas,
                this.rangeLabel, this.pointPanel,
                el('div', {class: 'wl'},
                   el('div', {class: 'wl-title'}, 'Window / level ', this.unit), this.level.element,
                   this.width.element, fit)),
        );
        this.fillPresets();
    }

    fillPresets() {
        const current = this.presetSelect.value;
        this.presetSelect.replaceChildren(
            el('option', {value: '', text: 'Custom'}),
            ...this.presets.map(
                (p) => el('option', {value: p.id, text: p.label, title: p.description})));
        this.presetSelect.value = this.presets.some((p) => p.id === current) ? current : '';
    }

    // The server's presets (editorPresets()); a preset named before they
    // arrived is applied now.
    setPresets(presets) {
        this.presets = presets;
        this.fillPresets();
        if (this.pendingPreset && this.presets.some((p) => p.id === this.pendingPreset)) {
            this.applyPreset(this.pendingPreset, true);
            this.pendingPreset = '';
        }
    }

    // dataset: catalog entry; histogram: {bins, value_range} or null;
    // preset: the name the server applied to it (dataset_opened.preset).
    setDataset(dataset, histogram, preset = '') {
        const vr = dataset?.value_range;
        this.range = Array.isArray(vr) && vr.length === 2 && Number.isFinite(vr[0]) &&
                Number.isFinite(vr[1]) && vr[1] > vr[0] ?
            [vr[0], vr[1]] :
            null;
        const hr = histogram?.value_range;
        this.histogram = histogram && Array.isArray(histogram.bins) && histogram.bins.length > 0 ?
            {
                bins: histogram.bins.map(Number),
                range: Array.isArray(hr) && hr[1] > hr[0] ? hr : this.range
            } :
            null;
        if (!this.range && this.histogram?.range)
            this.range = [this.histogram.range[0], this.histogram.range[1]];
        this.isCt = (dataset?.modality || '').toUpperCase() === 'CT';
        // Hounsfield units only when the range reaches air (-1000 HU); CT volumes
        // rescaled to 0..255 get the CT presets over their own range.
        this.isHu = this.isCt && !!this.range && this.range[0] <= -500;
        this.unit.textContent = this.range ? (this.isHu ? '(HU)' : '(data units)') : '(normalized)';
        const [lo, hi] = this.range || [0, 1];
        const span = hi - lo;
        for (const s of [this.level, this.width]) s.range.step = span > 50 ? 1 : span / 1000;
        this.level.range.min = this.level.number.min = lo;
        this.level.range.max = this.level.number.max = hi;
        this.width.range.min = this.width.number.min = span / 1000;
        this.width.range.max = this.width.number.max = span;
        this.fitWindow(false);
        if (preset && !this.applyPreset(preset, false)) this.pendingPreset = preset;
    }

    fitWindow(notify) {
        const [lo, hi] = this.range || [0, 1];
        this.setWindow(lo, hi, notify);
    }

    setWindow(lo, hi, notify) {
        const [min, max] = this.range || [0, 1];
        const span = max - min;
        if (!(hi > lo)) hi = lo + span / 1000;
        this.window = {lo, hi};
        this.level.set(round4((lo + hi) / 2));
        this.width.set(round4(hi - lo));
        this.rangeLabel.textContent =
            `${fmt(lo)} … ${fmt(hi)}${this.range ? ` of ${fmt(min)} … ${fmt(max)}` : ''}`;
        this.draw();
        if (notify) this.changed();
    }

    setWindowFromControls() {
        const level = Number(this.level.number.value);
        const width = Math.max(Number(this.width.number.value), 1e-9);
        this.setWindow(level - width / 2, level + width / 2, true);
    }

    // False when the server offers no preset of that name.
    applyPreset(id, notify) {
        const preset = this.presets.find((p) => p.id === id);
        if (!preset) return false;
        this.presetSelect.value = id;
        this.points = preset.points.map((p) => ({...p, color: [...p.color]}));
        this.selected = -1;
        // A data-domain preset keeps its own window (HU for CT) when the
        // dataset's range is known, as the server maps it.
        if (preset.window && this.range)
            this.setWindow(preset.window.lo, preset.window.hi, false);
        else
            this.fitWindow(false);
        this.syncPointPanel();
        if (notify) this.changed();
        return true;
    }

    // The editor state a reload restores (lastSession.js): the preset name
    // ('' when edited), window and points.
    saved() { return {preset: this.presetSelect.value, ...this.snapshot()}; }

    restore(state) {
        this.points = state.points.map((p) => ({x: p.x, color: [...p.color], alpha: p.alpha}))
                          .sort((a, b) => a.x - b.x);
        this.selected = -1;
        this.presetSelect.value =
            this.presets.some((p) => p.id === state.preset) ? state.preset : '';
        this.pendingPreset = '';
        this.setWindow(state.window.lo, state.window.hi, false);
        this.syncPointPanel();
    }

    changed() {
        this.draw();
        this.onChange();
    }

    markCustom() { this.presetSelect.value = ''; }

    // set_tf body: values non-decreasing (points are kept sorted).
    toMessage() {
        const useData = !!this.range;
        const {lo, hi} = this.window;
        const points = this.points.map(
            (p) => ({
                value: round6(useData ? lo + p.x * (hi - lo) : p.x),
                rgba: [...p.color.map((c) => round4(srgbToLinear(c))), round4(p.alpha)],
            }));
        return {domain: useData ? 'data' : 'normalized', points};
    }

    // Session resume and tests: the editor state as plain data.
    snapshot() {
        return {
            window: {...this.window},
            points: this.points.map((p) => ({...p, color: [...p.color]}))
        };
    }

    // ---- geometry
    plot() {
        const w = this.canvas.width;
        const h = this.canvas.height;
        return {x0: PAD, y0: PAD, w: w - 2 * PAD, h: h - 2 * PAD - 16, stripY: h - PAD - 12};
    }

    toCanvas(p) {
        const r = this.plot();
        return {x: r.x0 + p.x * r.w, y: r.y0 + (1 - p.alpha) * r.h};
    }

    fromEvent(e) {
        const rect = this.canvas.getBoundingClientRect();
        const sx = this.canvas.width / rect.width;
        const sy = this.canvas.height / rect.height;
        const r = this.plot();
        const cx = (e.clientX - rect.left) * sx;
        const cy = (e.clientY - rect.top) * sy;
        return {cx, cy, x: clamp01((cx - r.x0) / r.w), alpha: clamp01(1 - (cy - r.y0) / r.h)};
    }

    hit(cx, cy) {
        let best = -1;
        let bestD = HIT_RADIUS;
        this.points.forEach((p, i) => {
            const c = this.toCanvas(p);
            const d = Math.hypot(c.x - cx, c.y - cy);
            if (d <= bestD) {
                best = i;
                bestD = d;
            }
        });
        return best;
    }

    // ---- interaction
    down(e) {
        this.canvas.focus({preventScroll: true});
        const pos = this.fromEvent(e);
        let i = this.hit(pos.cx, pos.cy);
        if (i < 0) {
            if (this.points.length >= this.maxPoints) return;  // max_tf_points
            i = this.insert(pos.x, pos.alpha);
        }
        this.selected = i;
        this.drag = {index: i};
        this.canvas.setPointerCapture?.(e.pointerId);
        this.syncPointPanel();
        this.markCustom();
        this.changed();
    }

    move(e) {
        if (!this.drag) return;
        const pos = this.fromEvent(e);
        this.moveSelected(pos.x, pos.alpha);
    }

    // Neighbours bound x so the points stay sorted.
    moveSelected(x, alpha) {
        const i = this.selected;
        if (i < 0) return;
        const lo = i > 0 ? this.points[i - 1].x : 0;
        const hi = i < this.points.length - 1 ? this.points[i + 1].x : 1;
        this.points[i].x = Math.max(lo, Math.min(hi, x));
        this.points[i].alpha = clamp01(alpha);
        this.markCustom();
        this.syncPointPanel();
        this.changed();
    }

    insert(x, alpha) {
        let i = this.points.findIndex((p) => p.x > x);
        if (i < 0) i = this.points.length;
        const a = this.points[i - 1];
        const b = this.points[i];
        const color = a && b ? mixSrgb(a.color, b.color, (x - a.x) / Math.max(1e-9, b.x - a.x)) :
                               (a || b)?.color || [1, 1, 1];
        this.points.splice(i, 0, {x, color, alpha});
        return i;
    }

    removeAt(e) {
        const pos = this.fromEvent(e);
        const i = this.hit(pos.cx, pos.cy);
        if (i >= 0) {
            this.selected = i;
            this.removeSelected();
        }
    }

    removeSelected() {
        if (this.selected < 0 || this.points.length <= 2) return;
        this.points.splice(this.selected, 1);
        this.selected = -1;
        this.markCustom();
        this.syncPointPanel();
        this.changed();
    }

    editSelected({color, alpha}) {
        const p = this.points[this.selected];
        if (!p) return;
        if (color) p.color = color;
        if (alpha !== undefined) p.alpha = alpha;
        this.markCustom();
        this.changed();
    }

    setSelectedValue(value) {
        const {lo, hi} = this.window;
        if (this.selected < 0 || !Number.isFinite(value)) return;
        const x = this.range ? (value - lo) / (hi - lo) : value;
        this.moveSelected(clamp01(x), this.points[this.selected].alpha);
    }

    key(e) {
        if (this.selected < 0) return;
        const p = this.points[this.selected];
        const step = e.shiftKey ? 0.05 : 0.01;
        if (e.key === 'Delete' || e.key === 'Backspace')
            this.removeSelected();
        else if (e.key === 'ArrowLeft')
            this.moveSelected(p.x - step, p.alpha);
        else if (e.key === 'ArrowRight')
            this.moveSelected(p.x + step, p.alpha);
        else if (e.key === 'ArrowUp')
            this.moveSelected(p.x, p.alpha + step);
        else if (e.key === 'ArrowDown')
            this.moveSelected(p.x, p.alpha - step);
        else if (e.key === 'Tab' && !e.shiftKey && this.selected < this.points.length - 1)
            ++this.selected;
        else
            return;
        e.preventDefault();
        this.syncPointPanel();
        this.draw();
    }

    syncPointPanel() {
        const p = this.points[this.selected];
        this.pointPanel.classList.toggle('disabled', !p);
        for (const c of [this.color, this.value, this.opacity, this.removeButton]) c.disabled = !p;
        if (!p) return;
        const {lo, hi} = this.window;
        this.color.value = srgbToHex(p.color);
        this.value.value = round4(this.range ? lo + p.x * (hi - lo) : p.x);
        this.opacity.value = round4(p.alpha);
    }

    // ---- drawing
    draw() {
        const ctx = this.canvas.getContext('2d');
        const {width, height} = this.canvas;
        const r = this.plot();
        ctx.clearRect(0, 0, width, height);
        ctx.fillStyle = '#15181d';
        ctx.fillRect(0, 0, width, height);
        this.drawHistogram(ctx, r);
        // Colour strip: colour with opacity over a checkerboard.
        for (let x = 0; x < r.w; ++x) {
            const t = x / (r.w - 1);
            const {color, alpha} = this.sample(t);
            const check = (Math.floor(x / 6) % 2) ? 90 : 50;
            ctx.fillStyle = `rgb(${check},${check},${check})`;
            ctx.fillRect(r.x0 + x, r.stripY, 1, 12);
            ctx.fillStyle =
                `rgba(${color.map((c) => Math.round(c * 255)).join(',')},${Math.max(alpha, 0.15)})`;
            ctx.fillRect(r.x0 + x, r.stripY, 1, 12);
        }
        // Opacity curve and points.
        ctx.strokeStyle = '#e6e6e6';
        ctx.lineWidth = 1.5;
        ctx.beginPath();
        this.points.forEach((p, i) => {
            const c = this.toCanvas(p);
            if (i === 0) ctx.moveTo(r.x0, c.y);
            ctx.lineTo(c.x, c.y);
            if (i === this.points.length - 1) ctx.lineTo(r.x0 + r.w, c.y);
        });
        ctx.stroke();
        this.points.forEach((p, i) => {
            const c = this.toCanvas(p);
            ctx.beginPath();
            ctx.arc(c.x, c.y, i === this.selected ? 6 : 4.5, 0, 2 * Math.PI);
            ctx.fillStyle = srgbToHex(p.color);
            ctx.fill();
            ctx.strokeStyle = i === this.selected ? '#4cc2ff' : '#000';
            ctx.lineWidth = i === this.selected ? 2.5 : 1.5;
            ctx.stroke();
        });
        if (!this.histogram) {
            ctx.fillStyle = '#6b7380';
            ctx.font = '10px sans-serif';
            ctx.fillText('no histogram from server', r.x0 + 4, r.y0 + 10);
        }
    }

    drawHistogram(ctx, r) {
        if (!this.histogram || !this.histogram.range) return;
        const {bins, range} = this.histogram;
        const [hmin, hmax] = range;
        const {lo, hi} = this.window;
        const logMax = Math.log1p(bins.reduce((a, b) => Math.max(a, b), 0));
        if (!(logMax > 0)) return;
        ctx.fillStyle = 'rgba(120,140,170,0.45)';
        for (let x = 0; x < r.w; ++x) {
            const v = lo + ((x + 0.5) / r.w) * (hi - lo);
            const b = Math.floor(((v - hmin) / (hmax - hmin)) * bins.length);
            if (b < 0 || b >= bins.length) continue;
            const hgt = (Math.log1p(bins[b]) / logMax) * r.h;
            ctx.fillRect(r.x0 + x, r.y0 + r.h - hgt, 1, hgt);
        }
    }

    // Piecewise-linear colour and opacity at x (clamped at the ends).
    sample(x) {
        const pts = this.points;
        if (x <= pts[0].x) return pts[0];
        for (let i = 1; i < pts.length; ++i) {
            if (x <= pts[i].x) {
                const a = pts[i - 1];
                const b = pts[i];
                const t = (x - a.x) / Math.max(1e-9, b.x - a.x);
                return {
                    color: mixSrgb(a.color, b.color, t),
                    alpha: a.alpha + (b.alpha - a.alpha) * t
                };
            }
        }
        return pts[pts.length - 1];
    }
}

function fmt(v) { return Math.abs(v) >= 100 ? v.toFixed(0) : String(Number(v.toPrecision(3))); }

function round6(v) { return Math.round(v * 1e6) / 1e6; }
