// The orientation cube's math (orientationCube.js) in Node, no browser:
// screen rows from the orbit camera and the server's patient_to_world, the
// face towards the viewer and the edge labels for known cameras.

import assert from 'node:assert/strict';
import {test} from 'node:test';

import {OrbitCamera} from '../../client/web/js/camera.js';
import {
    directionLabel, orientationOf, screenFromPatient
} from '../../client/web/js/orientationCube.js';

// A scanned volume as the server places it: world = (L, S, -P) of LPS.
const SCANNED = [1, 0, 0, 0, 0, 1, 0, -1, 0];

function cameraAt(azimuth, elevation) {
    const c = new OrbitCamera();
    c.azimuth = azimuth;
    c.elevation = elevation;
    return c.basis();
}

test('direction labels: strongest axis first, 0.1 of the unit vector', () => {
    assert.equal(directionLabel([1, 0, 0]), 'L');
    assert.equal(directionLabel([0, -0.8, 0.6]), 'AS');
    assert.equal(directionLabel([-0.05, 0, -2]), 'I');
    assert.equal(directionLabel([0.2, -1, 0]), 'AL');
    assert.equal(directionLabel([0, 0, 0]), '');
});

test('a scanned volume seen from the front, the left and above', () => {
    const front = orientationOf(screenFromPatient(cameraAt(0, 0), SCANNED));
    assert.equal(front.front, 'A');
    assert.deepEqual(front.edges, {left: 'R', right: 'L', top: 'S', bottom: 'I'});
    const left = orientationOf(screenFromPatient(cameraAt(90, 0), SCANNED));
    assert.equal(left.front, 'L');
    assert.deepEqual(left.edges, {left: 'A', right: 'P', top: 'S', bottom: 'I'});
    const above = orientationOf(screenFromPatient(cameraAt(0, 89), SCANNED));
    assert.equal(above.front, 'S');
    assert.equal(above.edges.top, 'P');
    const behind = orientationOf(screenFromPatient(cameraAt(180, 0), SCANNED));
    assert.equal(behind.front, 'P');
    assert.equal(behind.edges.right, 'R');
    // The home camera (30, 20): mostly from the front, a little from the left.
    const home = orientationOf(screenFromPatient(cameraAt(30, 20), SCANNED));
    assert.equal(home.front, 'A');
    assert.equal(home.edges.right, 'LP');
});

test('a synthetic volume keeps its index axes: the camera at +z sees S', () => {
    const m = screenFromPatient(cameraAt(0, 0));  // identity patient_to_world
    assert.equal(orientationOf(m).front, 'S');
    assert.deepEqual(orientationOf(m).edges, {left: 'R', right: 'L', top: 'P', bottom: 'A'});
});

test('the screen rows are a rotation', () => {
    const m = screenFromPatient(cameraAt(37, -24), SCANNED);
    for (let r = 0; r < 3; ++r)
        for (let s = 0; s < 3; ++s) {
            const dot = m[3 * r] * m[3 * s] + m[3 * r + 1] * m[3 * s + 1] + m[3 * r + 2] * m[3 * s + 2];
            assert.ok(Math.abs(dot - (r === s ? 1 : 0)) < 1e-12);
        }
});
