// The first-run modules of the web client in Node, no browser: the fps
// figure (statsOverlay.js frameRate), the server's presets in the editor's
// form (serverPresets.js) and what a reload restores (lastSession.js).

import assert from 'node:assert/strict';
import {test} from 'node:test';

import {loadLastSession, saveLastSession} from '../../client/web/js/lastSession.js';
import {editorPresets} from '../../client/web/js/serverPresets.js';
import {bitRate, codecName, frameRate, linkLines} from '../../client/web/js/statsOverlay.js';

test('fps is the rate of frames received, slow streams included', () => {
    const sixty = Array.from({length: 120}, (_, i) => (i * 1000) / 60);
    assert.ok(Math.abs(frameRate(sixty, 2000) - 60) < 0.01);
    // One frame every 1.5 s, read between frames: 0.67, not 0.
    const slow = [0, 1500, 3000, 4500];
    assert.ok(Math.abs(frameRate(slow, 5200) - 1 / 1.5) < 1e-9);
    // Bursts (interactive + final) 1.2 s apart never read 0 between them.
    const bursts = [0, 80, 1200, 1280, 2400, 2480];
    for (let now = 2480; now < 3600; now += 100) assert.ok(frameRate(bursts, now) > 0, `at ${now}`);
    // Stopped: 0.
    assert.equal(frameRate(sixty, 4500), 0);
    assert.equal(frameRate([], 0), 0);
    assert.equal(frameRate([5], 6), 0);
});

test('the bit rate counts every encoding\'s frames and stops with them', () => {
    // 30 frames a second of 10 000 bytes: 2.4 Mbit/s.
    const frames = Array.from({length: 61}, (_, i) => [(i * 1000) / 30, 10000]);
    assert.ok(Math.abs(bitRate(frames, 2000) - 2.44e6) < 0.01e6, `${bitRate(frames, 2000)}`);
    assert.ok(Number.isNaN(bitRate(frames, 4100)), 'no frames for 2 s: no figure');
    assert.ok(Number.isNaN(bitRate([[0, 5]], 1)));
    assert.equal(codecName('h264'), 'h264 (WebCodecs)');
    assert.equal(codecName('jpeg'), 'jpeg (createImageBitmap)');
});

test('the link estimate shows its round trip, rate and adaptation level', () => {
    assert.deepEqual(linkLines(null), []);
    const lines = linkLines({rtt_min_ms: 40.25, delivery_kbps: 9851.5, level: 3,
                             scale_factor: 0.85, jpeg_quality: 50});
    assert.equal(lines.length, 2);
    assert.match(lines[0], /rtt 40\.3 ms +9\.85 Mbit\/s/);
    assert.match(lines[1], /level 3 +scale 0\.85 +q 50/);
});

test('server presets map to the editor with their window and sRGB colours', () => {
    const [hu, ramp, ...rest] = editorPresets({
        presets: [
            {
                name: 'ct-skin-bone',
                description: 'CT',
                modality: 'CT',
                transfer_function: {
                    domain: 'data',
                    points: [
                        {value: -1000, rgba: [0, 0, 0, 0]}, {value: 0, rgba: [0.2140, 1, 1, 0.5]},
                        {value: 1000, rgba: [1, 1, 1, 1]}
                    ]
                }
            },
            {name: 'grey', transfer_function: {points: [{value: 0.25, rgba: [0, 0, 0, 0]}]}},
            {name: '', transfer_function: {points: [{value: 0, rgba: [0, 0, 0, 0]}]}},
            {name: 'no-points', transfer_function: {}},
            {name: 'bad-point', transfer_function: {points: [{value: 'x', rgba: [0, 0, 0, 0]}]}},
        ]
    });
    assert.equal(rest.length, 0, 'malformed presets are skipped');
    assert.deepEqual(hu.window, {lo: -1000, hi: 1000});
    assert.deepEqual(hu.points.map((p) => p.x), [0, 0.5, 1]);
    assert.ok(Math.abs(hu.points[1].color[0] - 0.5) < 1e-3, 'linear 0.214 is sRGB 0.5');
    assert.equal(hu.points[1].alpha, 0.5);
    assert.equal(hu.modality, 'CT');
    assert.equal(ramp.window, null, 'a normalized preset spans the dataset range');
    assert.equal(ramp.points[0].x, 0.25);
});

test('what a reload restores is checked when read back', () => {
    const store = new Map();
    const storage = {getItem: (k) => store.get(k) ?? null, setItem: (k, v) => store.set(k, v)};
    const tf = {dataset: 'demo:chest-ct', preset: '', window: {lo: -1, hi: 1},
                points: [{x: 0, color: [0, 0, 0], alpha: 0}, {x: 1, color: [1, 1, 1], alpha: 1}]};
    saveLastSession({dataset: 'demo:chest-ct', method: {name: 'phong', parameters: {a: 1}}, tf},
                    storage);
    assert.deepEqual(loadLastSession(storage),
                     {dataset: 'demo:chest-ct', method: {name: 'phong', parameters: {a: 1}}, tf});
    store.set('obscura-last-session', '{not json');
    assert.deepEqual(loadLastSession(storage), {});
    store.set('obscura-last-session', JSON.stringify({
        dataset: 7,
        method: {name: 'phong', parameters: []},
        tf: {...tf, window: {lo: 1, hi: 1}},
    }));
    assert.deepEqual(loadLastSession(storage), {method: {name: 'phong', parameters: {}}},
                     'a bad dataset and window are dropped, bad parameters emptied');
    assert.deepEqual(loadLastSession(null), {});
});
