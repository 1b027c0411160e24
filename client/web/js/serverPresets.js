// The server's transfer-function presets (list_presets, PROTOCOL.md
// "presets") in the editor's form. The server is the one source: this
// client keeps no presets of its own. A preset in the data domain carries
// its window in data units (Hounsfield units for the CT presets): its first
// and last points; a normalized one spans the dataset's whole range.

import {clamp01, linearToSrgb} from './color.js';

const MAX_PRESETS = 256;
const MAX_POINTS = 4096;

// presets message -> [{id, label, description, modality, window, points}],
// window {lo, hi} in data units or null (the whole range), points
// [{x, color: sRGB [r,g,b], alpha}] with x in [0, 1] across the window.
// Malformed entries are skipped: what the server sends is checked here.
export function editorPresets(message) {
    const list = Array.isArray(message?.presets) ? message.presets.slice(0, MAX_PRESETS) : [];
    return list.map(toEditorPreset).filter((p) => p !== null);
}

function toEditorPreset(preset) {
    const tf = preset?.transfer_function;
    if (typeof preset?.name !== 'string' || !preset.name || !Array.isArray(tf?.points)) return null;
    const raw = tf.points.slice(0, MAX_POINTS).filter(validPoint);
    if (raw.length === 0) return null;
    const data = tf.domain === 'data';
    const lo = data ? raw[0].value : 0;
    const hi = data ? raw[raw.length - 1].value : 1;
    const span = hi > lo ? hi - lo : 1;
    return {
        id: preset.name,
        label: preset.name,
        description: typeof preset.description === 'string' ? preset.description : '',
        modality: typeof preset.modality === 'string' ? preset.modality : '',
        window: data ? {lo, hi: lo + span} : null,
        points: raw.map((p) => ({
                            x: clamp01((p.value - lo) / span),
                            color: p.rgba.slice(0, 3).map((c) => clamp01(linearToSrgb(c))),
                            alpha: clamp01(p.rgba[3]),
                        })),
    };
}

function validPoint(p) {
    return p && Number.isFinite(p.value) && Array.isArray(p.rgba) && p.rgba.length === 4 &&
        p.rgba.every(Number.isFinite);
}
