// Slice views in the web client (issue 19), in Chromium against a real
// obscura-server: the axial, coronal and sagittal panes show server frames
// with the orientation labels of view_state, window/level edits re-render
// them, a click on one view moves the others (linked picking), and the
// distance and angle tools list the server's measurements.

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
