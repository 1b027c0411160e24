// Colour conversions. The protocol's colours are linear RGB in [0, 1]; the
// page's colour inputs speak sRGB hex, so every colour crosses here.

export function hexToSrgb(hex) {
    const m = /^#?([0-9a-f]{6})$/i.exec(hex.trim());
    if (!m) return [1, 1, 1];
    const n = parseInt(m[1], 16);
    return [(n >> 16) & 255, (n >> 8) & 255, n & 255].map((c) => c / 255);
}

export function srgbToHex(rgb) {
    return '#' +
        rgb.map((c) => Math.round(clamp01(c) * 255).toString(16).padStart(2, '0')).join('');
}

export function srgbToLinear(c) {
    return c <= 0.04045 ? c / 12.92 : Math.pow((c + 0.055) / 1.055, 2.4);
}

export function linearToSrgb(c) {
    return c <= 0.0031308 ? c * 12.92 : 1.055 * Math.pow(c, 1 / 2.4) - 0.055;
}

export function hexToLinear(hex) { return hexToSrgb(hex).map((c) => round4(srgbToLinear(c))); }

export function clamp01(v) { return Math.max(0, Math.min(1, v)); }

export function round4(v) { return Math.round(v * 1e4) / 1e4; }

export function mixSrgb(a, b, t) { return a.map((c, i) => c + (b[i] - c) * t); }
