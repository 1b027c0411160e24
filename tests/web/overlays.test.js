// The 3D view's options in the web client (issue 19, viewOverlays.js), in
// Chromium against a real obscura-server: the Planes checkbox makes the
// server draw the slice views' planes into the 3D frames (the axial
// colour appears, and goes again when unchecked), and Annotate makes the
// screenshot button save the lossless PNG and an annotated copy.

import assert from 'node:assert/strict';
import {mkdtempSync, readFileSync} from 'node:fs';
import {tmpdir} from 'node:os';
import path from 'node:path';
import {after, before, test} from 'node:test';

import {crc32} from '../../client/web/js/protocol.js';

import {canvasPixels, decodePng, launchBrowser, startServer} from './harness.js';

let server;
let browser;
let page;
const pageErrors = [];

before(async () => {
    server = await startServer();
    browser = await launchBrowser();
    const context = await browser.newContext({viewport: {width: 1000, height: 760}, acceptDownloads: true});
    page = await context.newPage();
    page.on('pageerror', (e) => pageErrors.push(e.message));
    page.on('console', (m) => m.type() === 'error' && pageErrors.push(m.text()));
    await page.goto(`${server.url}/?size=128x128&dataset=demo:phantom:32&encoding=png`);
    // The slice panes have their views (sliceViews.js makes them).
    await page.waitForFunction(
        () => Number(document.querySelector('.slice-pane[data-view=axial]')?.dataset.frames || 0) > 0,
        null, {timeout: 60000, polling: 100});
});

after(async () => {
    await browser?.close();
    await server?.stop();
});

// Pixels of the 3D canvas near the axial plane's colour (#f5c542 at the
// outline's opacity 0.9, over whatever is below).
async function axialPixels() {
    const {data} = await canvasPixels(page);
    let n = 0;
    for (let i = 0; i < data.length; i += 4) {
        const dr = data[i] - 220, dg = data[i + 1] - 177, db = data[i + 2] - 60;
        if (Math.abs(dr) < 28 && Math.abs(dg) < 28 && Math.abs(db) < 28 &&
            Math.abs(dr - dg) < 8 && Math.abs(dg - db) < 8)
            ++n;
    }
    return n;
}

async function waitAxialPixels(predicate, timeout = 60000) {
    const deadline = Date.now() + timeout;
    let n = await axialPixels();
    while (!predicate(n) && Date.now() < deadline) {
        await new Promise((r) => setTimeout(r, 200));
        n = await axialPixels();
    }
    return n;
}

test('the Planes checkbox draws the slice planes into the 3D view', async () => {
    assert.ok(await waitAxialPixels((n) => n === 0, 5000) === 0, 'planes before asking');
    await page.check('#planes');
    const on = await waitAxialPixels((n) => n > 30);
    assert.ok(on > 30, `no axial outline in the 3D view (${on} pixels)`);
    await page.uncheck('#planes');
    assert.equal(await waitAxialPixels((n) => n === 0), 0, 'the outline stayed');
    assert.deepEqual(pageErrors, []);
});

test('Annotate saves the lossless screenshot and an annotated copy', async () => {
    await page.check('#annotate');
    const saved = [];
    const done = new Promise((resolve) => page.on('download', (d) => {
        saved.push(d);
        if (saved.length === 2) resolve();
    }));
    await page.click('#shot');
    await Promise.race([done, new Promise((r) => setTimeout(r, 60000))]);
    assert.equal(saved.length, 2, 'two files');
    const dir = mkdtempSync(path.join(tmpdir(), 'obscura-annotate-'));
    const files = {};
    for (const d of saved) {
        const target = path.join(dir, d.suggestedFilename());
        await d.saveAs(target);
        files[/-annotated\.png$/.test(target) ? 'annotated' : 'still'] = decodePng(readFileSync(target));
    }
    assert.ok(files.still && files.annotated, Object.keys(files).join(','));
    const info = await page.evaluate(() => window.obscura.screenshot.last);
    assert.equal(crc32(files.still.rgba), info.checksum, 'the lossless file is the checksummed still');
    assert.equal(files.annotated.width, files.still.width);
    let differing = 0;
    for (let i = 0; i < files.still.rgba.length; ++i)
        differing += files.still.rgba[i] !== files.annotated.rgba[i];
    assert.ok(differing > 100, 'the copy has annotations');
    assert.deepEqual(pageErrors, []);
});
