// Slice views in the web client (issue 19), in Chromium against a real
// obscura-server: the axial, coronal and sagittal panes show server frames
// with the orientation labels of view_state, window/level edits re-render
// them, a click on one view moves the others (linked picking), the
// distance and angle tools list the server's measurements, and the value,
// sphere and box tools list the server's values and region statistics,
// checked against the lattice of the phantom's voxel centres.

import assert from 'node:assert/strict';
import {after, before, test} from 'node:test';

import {launchBrowser, startServer} from './harness.js';

let server;
let browser;
let page;
const pageErrors = [];

before(async () => {
    server = await startServer();
    browser = await launchBrowser();
    const context = await browser.newContext({viewport: {width: 1000, height: 760}});
    page = await context.newPage();
    page.on('pageerror', (e) => pageErrors.push(e.message));
    page.on('console', (m) => m.type() === 'error' && pageErrors.push(m.text()));
    await page.goto(`${server.url}/?size=96x96&dataset=demo:phantom:32&encoding=png`);
});

after(async () => {
    await browser?.close();
    await server?.stop();
});

const pane = (view) => `.slice-pane[data-view=${view}]`;

async function frames(view) {
    return Number(await page.getAttribute(pane(view), 'data-frames') || 0);
}

async function waitFrames(view, more, timeout = 60000) {
    await page.waitForFunction(
        ([v, n]) => Number(document.querySelector(`.slice-pane[data-view=${v}]`)?.dataset.frames ||
                           0) >= n,
        [view, more], {timeout, polling: 50});
}

// Mean grey and the number of distinct greys of a pane's image.
async function paneStats(view) {
    return page.evaluate((v) => {
        const c = document.querySelector(`.slice-pane[data-view=${v}] canvas`);
        const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
        let sum = 0;
        const greys = new Set();
        for (let i = 0; i < d.length; i += 4) {
            sum += d[i];
            greys.add(d[i]);
        }
        return {mean: sum / (d.length / 4), distinct: greys.size, width: c.width};
    }, view);
}

async function clickPane(view, x, y) {
    const box = await page.locator(`${pane(view)} .slice-overlay`).boundingBox();
    await page.mouse.click(box.x + x, box.y + y);
}

test('three slice views show frames with orientation labels', async () => {
    for (const view of ['axial', 'coronal', 'sagittal']) await waitFrames(view, 1);
    const axial = await paneStats('axial');
    assert.equal(axial.width, 192);
    assert.ok(axial.mean > 5 && axial.distinct > 3, `axial image is blank: ${JSON.stringify(axial)}`);
    const label = (view, edge) => page.textContent(`${pane(view)} .slice-label.${edge}`);
    assert.deepEqual(
        [await label('axial', 'left'), await label('axial', 'right'), await label('axial', 'top'),
         await label('axial', 'bottom')],
        ['R', 'L', 'A', 'P']);
    assert.equal(await label('coronal', 'top'), 'S');
    assert.equal(await label('sagittal', 'left'), 'A');
    assert.deepEqual(pageErrors, []);
});

test('a window/level edit re-renders the slices', async () => {
    const before = await paneStats('axial');
    const seen = await frames('axial');
    await page.fill('input[name=slice-window]', '40');
    await page.fill('input[name=slice-level]', '200');
    await page.dispatchEvent('input[name=slice-level]', 'change');
    await waitFrames('axial', seen + 1);
    await page.waitForTimeout(200);
    const after = await paneStats('axial');
    assert.ok(Math.abs(after.mean - before.mean) > 3,
              `window/level did not change the image: ${before.mean} -> ${after.mean}`);
});

test('clicking the axial view moves the coronal and sagittal slices', async () => {
    const center = (view) => page.getAttribute(pane(view), 'data-center');
    const axialBefore = await center('axial');
    const coronalBefore = await center('coronal');
    const sagittalBefore = await center('sagittal');
    const coronalFrames = await frames('coronal');
    await page.selectOption('select[name=slice-tool]', 'pick');
    await page.evaluate(() => {
        window.__picks = [];
        window.obscura.connection.addEventListener(
            'pick_result', (e) => window.__picks.push(e.detail.message));
    });
    await clickPane('axial', 40, 150);
    await page.waitForFunction(
        (c) => document.querySelector('.slice-pane[data-view=coronal]').dataset.center !== c,
        coronalBefore, {timeout: 30000, polling: 50});
    await waitFrames('coronal', coronalFrames + 1);
    assert.notEqual(await center('sagittal'), sagittalBefore);
    assert.equal(await center('axial'), axialBefore, 'the picked view stays');
    // The picked point (pick_result, patient mm): coronal planes are
    // y = const, sagittal planes x = const.
    const pick = await page.evaluate(() => window.__picks.at(-1));
    assert.equal(pick.view, 'axial');
    assert.ok(pick.hit);
    const [px, py] = pick.position;
    const coronal = (await center('coronal')).split(',').map(Number);
    const sagittal = (await center('sagittal')).split(',').map(Number);
    assert.ok(Math.abs(coronal[1] - py) < 0.01, `coronal y ${coronal[1]} vs ${py}`);
    assert.ok(Math.abs(sagittal[0] - px) < 0.01, `sagittal x ${sagittal[0]} vs ${px}`);
});

test('distance and angle tools list the server measurements', async () => {
    const mmPerPixel = await page.evaluate(() => {
        const s = window.obscura.slices.states.get('axial').pixel_to_patient.step_x;
        return Math.hypot(...s);
    });
    await page.selectOption('select[name=slice-tool]', 'distance');
    await clickPane('axial', 20, 100);
    await clickPane('axial', 120, 100);
    const item = page.locator('.measurements li[data-kind=distance]');
    await item.first().waitFor({timeout: 30000});
    const text = await item.first().textContent();
    const mm = Number(/distance ([0-9.]+) mm/.exec(text)?.[1]);
    // 100 CSS pixels on a 192-pixel pane drawn at 192 CSS pixels.
    assert.ok(Math.abs(mm - 100 * mmPerPixel) < 0.05, `${text} vs ${100 * mmPerPixel} mm`);

    await page.selectOption('select[name=slice-tool]', 'angle');
    await clickPane('axial', 50, 40);
    await clickPane('axial', 50, 140);
    await clickPane('axial', 150, 140);
    const angle = page.locator('.measurements li[data-kind=angle]');
    await angle.first().waitFor({timeout: 30000});
    const degrees = Number(/angle ([0-9.]+)/.exec(await angle.first().textContent())?.[1]);
    assert.ok(Math.abs(degrees - 90) < 0.5, `angle ${degrees}`);
    assert.deepEqual(pageErrors, []);
});

// Measurements sent by the page, captured from the connection.
async function captureMeasurements() {
    await page.evaluate(() => {
        window.__measurements = [];
        window.obscura.connection.addEventListener(
            'measurement', (e) => window.__measurements.push(e.detail.message));
    });
}

// The CSS pixel of the axial pane that shows patient point (x, y) on its
// plane (the pane is drawn 1:1; axial: step_x along +x, step_y along +y).
async function axialPixelOf(x, y) {
    const map = await page.evaluate(() => window.obscura.slices.states.get('axial').pixel_to_patient);
    return [(x - map.top_left[0]) / map.step_x[0], (y - map.top_left[1]) / map.step_y[1]];
}

// Voxel centres of demo:phantom:32 (1 mm spacing, identity direction, grid
// origin `origin`) inside a region, by the server's rule: the closed region
// with a tolerance of 1e-9 of its size (docs/mpr.md section 6).
function latticeCount(origin, inside) {
    let n = 0;
    for (let k = 0; k < 32; ++k)
        for (let j = 0; j < 32; ++j)
            for (let i = 0; i < 32; ++i)
                if (inside([origin[0] + i, origin[1] + j, origin[2] + k])) ++n;
    return n;
}

const statsOf = (text) => {
    const m = /mean (-?[0-9.]+) (.+?), min (-?[0-9.]+), max (-?[0-9.]+), SD ([0-9.]+), (\d+) voxels/.exec(
        text);
    assert.ok(m, `no statistics in "${text}"`);
    return {mean: Number(m[1]), unit: m[2], min: Number(m[3]), max: Number(m[4]), sd: Number(m[5]),
            count: Number(m[6])};
};

// Inside the phantom's brain, away from its inner structures, the grey is
// skull + brain = (1.0 - 0.8) * 255 = 51 (Kak & Slaney's table, modified
// levels): normalised (0.3, -0.4) on the axial plane through the centre.
const BRAIN = 51;
let origin = null;

// The region tests need a volume of known geometry: open the 32^3 phantom
// and wait for the axial view's state for it.
async function openPhantom() {
    await page.evaluate(() => {
        const c = window.obscura.connection;
        window.__opened = false;
        window.__axialState = false;
        c.addEventListener('dataset_opened', () => (window.__opened = true));
        c.addEventListener('view_state', (e) => {
            if (window.__opened && e.detail.message.view === 'axial') window.__axialState = true;
        });
        window.obscura.open('demo:phantom:32');
    });
    await page.waitForFunction(() => window.__axialState, null, {timeout: 60000, polling: 50});
}

test('the value tool lists the value at a clicked point with its voxel', async () => {
    await openPhantom();
    await captureMeasurements();
    await page.selectOption('select[name=slice-tool]', 'value');
    const before = await page.locator('.measurements li[data-kind=value]').count();
    await clickPane('axial', 96, 96);
    const item = page.locator('.measurements li[data-kind=value]').nth(before);
    await item.waitFor({timeout: 30000});
    const text = await item.textContent();
    const m = await page.evaluate(() => window.__measurements.at(-1));
    assert.equal(m.kind, 'value');
    // The page shows the server's value, voxel and unit (synthetic: data units).
    assert.match(text, new RegExp(`value ${m.value.toFixed(1)} data units at voxel \\(${
                                      m.voxel.join(', ')}\\)`));
    // The centre of the phantom is brain.
    assert.ok(Math.abs(m.value - BRAIN) < 0.5, `value at the centre ${m.value}`);
    // The grid origin: patient point minus its continuous index (1 mm voxels).
    origin = m.points[0].map((p, i) => p - m.index[i]);
    assert.ok(origin.every((o) => Math.abs(o) < 1e-6), `phantom origin ${origin}`);
});

test('the sphere tool: centre and rim clicks give the voxels within the radius', async () => {
    const z = await page.evaluate(() => window.obscura.slices.states.get('axial').center[2]);
    const target = [16 * 1.3 - 0.5, 16 * 0.6 - 0.5];  // normalised (0.3, -0.4)
    const [u, v] = await axialPixelOf(...target);
    await page.selectOption('select[name=slice-tool]', 'sphere');
    await clickPane('axial', u, v);
    await clickPane('axial', u + 14, v);  // 14 pixels of 1/6 mm: r = 2.33 mm
    const item = page.locator('.measurements li[data-tool=sphere]');
    await item.first().waitFor({timeout: 30000});
    const stats = statsOf(await item.first().textContent());
    const m = await page.evaluate(() => window.__measurements.at(-1));
    const [c, rim] = m.points;
    assert.ok(Math.abs(c[2] - z) < 1e-9, 'the centre is on the axial plane');
    const r = Math.hypot(rim[0] - c[0], rim[1] - c[1], rim[2] - c[2]);
    assert.ok(Math.abs(r - 14 / 6) < 0.2, `radius ${r} mm`);
    const tol = 1e-9 * r;
    const expected = latticeCount(
        origin, (p) => Math.hypot(p[0] - c[0], p[1] - c[1], p[2] - c[2]) <= r + tol);
    assert.equal(stats.count, expected);
    assert.equal(m.count, expected);
    assert.ok(expected > 20, `${expected} voxels`);
    // A uniform part of the brain: every voxel is 51.
    assert.deepEqual([stats.mean, stats.min, stats.max, stats.sd], [BRAIN, BRAIN, BRAIN, 0]);
    // The finished circle is drawn on the overlay at its rim.
    const drawn = await page.evaluate(([x, y]) => {
        const o = document.querySelector('.slice-pane[data-view=axial] .slice-overlay');
        const d = o.getContext('2d').getImageData(Math.round(x) - 2, Math.round(y) - 2, 5, 5).data;
        let n = 0;
        for (let i = 3; i < d.length; i += 4) n += d[i] > 0 ? 1 : 0;
        return n;
    }, [u + 14, v]);
    assert.ok(drawn > 0, 'the sphere is drawn on the axial overlay');
});

test('the box tool: two corners on the slice, one voxel deep by default', async () => {
    const target = [16 * 1.3 - 0.5, 16 * 0.6 - 0.5];
    const [u, v] = await axialPixelOf(...target);
    await page.selectOption('select[name=slice-tool]', 'box');
    await clickPane('axial', u - 13, v - 9);
    await clickPane('axial', u + 11, v + 16);
    const item = page.locator('.measurements li[data-tool=box]');
    await item.first().waitFor({timeout: 30000});
    const stats = statsOf(await item.first().textContent());
    const m = await page.evaluate(() => window.__measurements.at(-1));
    const [a, b] = m.points;
    const zc = 0.5 * (a[2] + b[2]);
    const half = [Math.abs(b[0] - a[0]) / 2, Math.abs(b[1] - a[1]) / 2, 0.5];  // 1 mm deep
    const mid = [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1]), zc];
    const tol = 1e-9 * Math.max(...half);
    const expected = latticeCount(
        origin, (p) => p.every((x, i) => Math.abs(x - mid[i]) <= half[i] + tol));
    assert.equal(stats.count, expected);
    // Columns of voxel centres in the rectangle (4 mm x 4.2 mm), two planes
    // deep: the axial plane lies halfway between voxel planes 15 and 16.
    assert.ok(expected >= 2 * 4 * 4, `${expected} voxels`);
    assert.deepEqual([stats.mean, stats.min, stats.max, stats.sd], [BRAIN, BRAIN, BRAIN, 0]);
    // A depth typed in the panel is sent and used: 3 mm holds 4 planes.
    await page.fill('input[name=slice-box-depth]', '3');
    await clickPane('axial', u - 13, v - 9);
    await clickPane('axial', u + 11, v + 16);
    await item.nth(1).waitFor({timeout: 30000});
    assert.equal(statsOf(await item.nth(1).textContent()).count, 2 * expected);
    await page.fill('input[name=slice-box-depth]', '');
    assert.deepEqual(pageErrors, []);
});
