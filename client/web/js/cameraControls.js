// Mouse, touch and keyboard control of the orbit camera on the viewer canvas:
//   left drag: orbit   right/middle drag or shift+drag: pan   wheel: zoom
//   one finger: orbit   two fingers: pinch zoom and pan
//   arrows: orbit (shift: pan)   + / -: zoom   R: reset   O: projection
//   Alt+click: pick (onPick with the pixel in viewport coordinates)
// onChange() is called after every change; the app coalesces the sends.

const ORBIT_DEG_PER_PIXEL = 0.4;
const KEY_ORBIT_DEG = 5;
const KEY_PAN_PIXELS = 10;

export class CameraControls {
    constructor(element, camera, {onChange, onKey, onPick}) {
        this.onPick = onPick;
        this.element = element;
        this.camera = camera;
        this.onChange = onChange;
        this.onKey = onKey;         // other shortcuts: (key, event) -> handled?
        this.pointers = new Map();  // pointerId -> {x, y, button, shift}
        this.pinch = null;
        element.addEventListener('pointerdown', (e) => this.down(e));
        element.addEventListener('pointermove', (e) => this.move(e));
        element.addEventListener('pointerup', (e) => this.up(e));
        element.addEventListener('pointercancel', (e) => this.up(e));
        element.addEventListener('contextmenu', (e) => e.preventDefault());
        element.addEventListener('wheel', (e) => this.wheel(e), {passive: false});
        element.addEventListener('keydown', (e) => this.key(e));
        element.addEventListener('dblclick', () => this.reset());
    }

    viewportHeight() { return this.element.clientHeight || this.element.height || 1; }

    down(e) {
        this.element.focus({preventScroll: true});
        if (e.altKey && e.button === 0 && this.onPick) {
            const rect = this.element.getBoundingClientRect();
            const x = Math.floor(((e.clientX - rect.left) / rect.width) * this.element.width);
            const y = Math.floor(((e.clientY - rect.top) / rect.height) * this.element.height);
            this.onPick(x, y);
            e.preventDefault();
            return;
        }
        this.element.setPointerCapture?.(e.pointerId);
        this.pointers.set(
            e.pointerId, {x: e.clientX, y: e.clientY, button: e.button, shift: e.shiftKey});
        if (this.pointers.size === 2) this.pinch = this.pinchState();
        e.preventDefault();
    }

    move(e) {
        const p = this.pointers.get(e.pointerId);
        if (!p) return;
        const dx = e.clientX - p.x;
        const dy = e.clientY - p.y;
        p.x = e.clientX;
        p.y = e.clientY;
        if (this.pointers.size >= 2) {
            const now = this.pinchState();
            if (this.pinch && now.spread > 0) {
                this.camera.zoom(this.pinch.spread / now.spread);
                this.camera.pan(
                    now.cx - this.pinch.cx, now.cy - this.pinch.cy, this.viewportHeight());
            }
            this.pinch = now;
        } else if (p.button === 1 || p.button === 2 || p.shift || e.shiftKey) {
            this.camera.pan(dx, dy, this.viewportHeight());
        } else if (e.ctrlKey) {
            this.camera.zoom(Math.exp(dy * 0.01));
        } else {
            this.camera.orbit(-dx * ORBIT_DEG_PER_PIXEL, dy * ORBIT_DEG_PER_PIXEL);
        }
        if (dx || dy) this.onChange();
    }

    up(e) {
        this.pointers.delete(e.pointerId);
        this.pinch = this.pointers.size === 2 ? this.pinchState() : null;
    }

    pinchState() {
        const [a, b] = [...this.pointers.values()];
        return {spread: Math.hypot(a.x - b.x, a.y - b.y), cx: (a.x + b.x) / 2, cy: (a.y + b.y) / 2};
    }

    wheel(e) {
        e.preventDefault();
        const lines = e.deltaMode === 1 ? e.deltaY * 16 :
            e.deltaMode === 2           ? e.deltaY * 400 :
                                          e.deltaY;
        this.camera.zoom(Math.exp(lines * 0.0015));
        this.onChange();
    }

    reset() {
        this.camera.reset();
        this.onChange();
    }

    key(e) {
        if (e.altKey || e.metaKey || e.ctrlKey) return;
        const k = e.key;
        const h = this.viewportHeight();
        let changed = true;
        if (k === 'ArrowLeft')
            e.shiftKey ? this.camera.pan(-KEY_PAN_PIXELS, 0, h) :
                         this.camera.orbit(KEY_ORBIT_DEG, 0);
        else if (k === 'ArrowRight')
            e.shiftKey ? this.camera.pan(KEY_PAN_PIXELS, 0, h) :
                         this.camera.orbit(-KEY_ORBIT_DEG, 0);
        else if (k === 'ArrowUp')
            e.shiftKey ? this.camera.pan(0, -KEY_PAN_PIXELS, h) :
                         this.camera.orbit(0, KEY_ORBIT_DEG);
        else if (k === 'ArrowDown')
            e.shiftKey ? this.camera.pan(0, KEY_PAN_PIXELS, h) :
                         this.camera.orbit(0, -KEY_ORBIT_DEG);
        else if (k === '+' || k === '=')
            this.camera.zoom(1 / 1.15);
        else if (k === '-' || k === '_')
            this.camera.zoom(1.15);
        else if (k === 'r' || k === 'R')
            this.camera.reset();
        else if (k === 'o' || k === 'O')
            this.camera.toggleProjection();
        else {
            changed = false;
            if (this.onKey?.(k, e)) e.preventDefault();
        }
        if (changed) {
            e.preventDefault();
            this.onChange();
        }
    }
}
