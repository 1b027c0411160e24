// What the page remembers between visits (localStorage): the last dataset,
// method (with its parameters) and transfer function, restored on reload.
// URL parameters win over it; a remembered dataset that is gone from the
// catalog is dropped with its transfer function. Storage is user-writable:
// everything read back is checked.

const KEY = 'obscura-last-session';
const MAX_POINTS = 4096;

// The method a first visit opens with: ambient occlusion, the cheapest of
// the shadowed and AO methods measured on llvmpipe, lit (so the light
// widget acts on it) rather than its unshaded default (docs/web-client.md
// "First run").
export const FIRST_VIEW_METHOD = Object.freeze({name: 'dsat3d', parameters: {lighting: 'phong'}});

export function loadLastSession(storage = globalThis.localStorage) {
    let state;
    try {
        state = JSON.parse(storage?.getItem(KEY) || 'null');
    } catch {
        return {};
    }
    if (!state || typeof state !== 'object') return {};
    const out = {};
    if (typeof state.dataset === 'string' && state.dataset) out.dataset = state.dataset;
    if (typeof state.method?.name === 'string' && state.method.name)
        out.method = {
            name: state.method.name,
            parameters: isPlainObject(state.method.parameters) ? state.method.parameters : {},
        };
    if (validTf(state.tf)) out.tf = state.tf;
    return out;
}

// state: {dataset, method: {name, parameters}, tf: {dataset, preset, window, points}}.
export function saveLastSession(state, storage = globalThis.localStorage) {
    try {
        storage?.setItem(KEY, JSON.stringify(state));
    } catch {
        // Storage full or disabled (private mode): the next visit starts fresh.
    }
}

export function forgetLastSession(storage = globalThis.localStorage) {
    try {
        storage?.removeItem(KEY);
    } catch {
        // as above
    }
}

function isPlainObject(v) { return !!v && typeof v === 'object' && !Array.isArray(v); }

function validTf(tf) {
    if (!isPlainObject(tf) || typeof tf.dataset !== 'string') return false;
    const w = tf.window;
    if (!w || !Number.isFinite(w.lo) || !Number.isFinite(w.hi) || !(w.hi > w.lo)) return false;
    if (!Array.isArray(tf.points) || tf.points.length < 1 || tf.points.length > MAX_POINTS)
        return false;
    return tf.points.every(
        (p) => p && Number.isFinite(p.x) && p.x >= 0 && p.x <= 1 && Number.isFinite(p.alpha) &&
            Array.isArray(p.color) && p.color.length === 3 && p.color.every(Number.isFinite));
}
