// The 3D view's orientation cube and edge labels in Chromium against a real
// obscura-server: CT_pitch.nii.gz (an oblique NIfTI: rotated in the scanner,
// no shear) is placed by the server in patient orientation, so the camera in
// front of it sees the A face with R/L and S/I at the edges, and from the
// patient's left the L face; a synthetic volume keeps its index axes, so the
// same camera sees its S face. The page takes the rotation from
// dataset_opened.patient_to_world, not from a rule of its own.

import assert from 'node:assert/strict';
import path from 'node:path';
import {after, before, test} from 'node:test';

import {launchBrowser, SOURCE_ROOT, startServer} from './harness.js';

const DATA = path.resolve(SOURCE_ROOT, '../shared/data');
let server;
let browser;
let page;
const pageErrors = [];

before(async () => {
    server = await startServer(['--data', DATA]);
    browser = await launchBrowser();
    const context = await browser.newContext({viewport: {width: 800, height: 600}});
    page = await context.newPage();
    page.on('pageerror', (e) => pageErrors.push(e.message));
    await page.goto(`${server.url}/?size=96x96&dataset=CT_pitch.nii.gz&encoding=png`);
});

after(async () => {
    await browser?.close();
    await server?.stop();
});

// Puts the client's camera at (azimuth, elevation) and returns what the
// cube shows once it redrew: its front face and the four edge labels.
async function orientationAt(azimuth, elevation) {
    return page.evaluate(async ([az, el]) => {
        const app = window.obscura;
        app.camera.azimuth = az;
        app.camera.elevation = el;
        app.markDirty('camera');
        await new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r)));
        const label = (edge) => document.querySelector(`.view-label.${edge}`).textContent;
        return {
            front: document.querySelector('canvas.orientation-cube').dataset.front,
            edges: {left: label('left'), right: label('right'), top: label('top'),
                    bottom: label('bottom')},
        };
    }, [azimuth, elevation]);
}

test('the oblique CT: the cube and labels follow patient orientation', async () => {
    await page.waitForFunction(
        () => window.obscura.orientation.patientToWorld &&
            document.querySelector('canvas.orientation-cube').dataset.front,
        null, {timeout: 60000, polling: 50});
    const rotation = await page.evaluate(() => window.obscura.orientation.patientToWorld);
    const scanned = [1, 0, 0, 0, 0, 1, 0, -1, 0];  // world = (L, S, -P)
    rotation.forEach((v, i) => assert.ok(Math.abs(v - scanned[i]) < 1e-6, `${rotation}`));
    assert.deepEqual(await orientationAt(0, 0),
                     {front: 'A', edges: {left: 'R', right: 'L', top: 'S', bottom: 'I'}});
    assert.deepEqual(await orientationAt(90, 0),
                     {front: 'L', edges: {left: 'A', right: 'P', top: 'S', bottom: 'I'}});
    assert.equal((await orientationAt(0, 89)).front, 'S');
    // The home view (30, 20): from the front and a little from the left.
    const home = await orientationAt(30, 20);
    assert.equal(home.front, 'A');
    assert.equal(home.edges.right, 'LP');
    // The cube is drawn: opaque pixels in the middle of its canvas.
    const drawn = await page.evaluate(() => {
        const c = document.querySelector('canvas.orientation-cube');
        const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
        let n = 0;
        for (let i = 3; i < d.length; i += 4) n += d[i] > 0 ? 1 : 0;
        return n / (c.width * c.height);
    });
    assert.ok(drawn > 0.2, `cube covers ${drawn} of its canvas`);
});

test('a synthetic volume: the same camera sees its S face', async () => {
    await page.evaluate(() => window.obscura.open('demo:phantom:32'));
    await page.waitForFunction(
        () => window.obscura.orientation.patientToWorld?.[5] === 0, null,
        {timeout: 60000, polling: 50});
    assert.deepEqual(await orientationAt(0, 0),
                     {front: 'S', edges: {left: 'R', right: 'L', top: 'P', bottom: 'A'}});
    assert.deepEqual(pageErrors, []);
});
