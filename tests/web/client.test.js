// Real-browser tests of the web client: a real obscura-server, headless
// Chromium, the page served at /. Viewports are 128x128 (URL parameter
// size) so llvmpipe renders quickly. Tests run in order on one page; each
// asserts on pixels or on what the user sees.

import assert from 'node:assert/strict';
import {mkdtempSync, readFileSync, writeFileSync} from 'node:fs';
import {tmpdir} from 'node:os';
import path from 'node:path';
import {after, before, test} from 'node:test';

import {crc32} from '../../client/web/js/protocol.js';

import {canvasPixels, contentStats, decodePng, lastSeq, launchBrowser, meanAbsDiff, startServer, waitForNewFinal} from './harness.js';

const SIZE = 128;
// Frames differ "visibly" above this mean absolute difference (0..255).
const CHANGE_THRESHOLD = 1.0;

let server;
let browser;
let page;
const pageErrors = [];

before(async () => {
    server = await startServer();
    browser = await launchBrowser();
    const context = await browser.newContext(
        {viewport: {width: 900, height: 640}, acceptDownloads: true, hasTouch: true});
    page = await context.newPage();
    page.on('pageerror', (e) => pageErrors.push(e.message));
    page.on('console', (m) => m.type() === 'error' && pageErrors.push(m.text()));
    // The method the server lists first, as these tests were written for
    // (a first visit would open on lastSession.js FIRST_VIEW_METHOD).
    await page.goto(
        `${server.url}/?size=${SIZE}x${SIZE}&dataset=demo:phantom&encoding=png` +
        '&method=emission-absorption');
});

after(async () => {
    await browser?.close();
    await server?.stop();
});

async function settledImage(afterSeq) {
    await waitForNewFinal(page, afterSeq);
    return canvasPixels(page);
}

test('page loads and connects', async () => {
    await page.waitForFunction(
        () => document.getElementById('conn').textContent === 'connected', null, {timeout: 30000});
    assert.equal(await page.title(), 'Obscura');
    const methods = await page.$$eval('select[name=method] option', (o) => o.map((x) => x.value));
    assert.ok(methods.length >= 1, 'method selector filled from welcome');
    await page.waitForFunction(
        () => document.querySelectorAll('select[name=dataset] option[value]').length > 0, null,
        {timeout: 30000});
    const datasets = await page.$$eval('select[name=dataset] option', (o) => o.map((x) => x.value));
    assert.ok(datasets.includes('demo:phantom'), `dataset list: ${datasets}`);
});

test('a non-blank frame appears', async () => {
    const image = await settledImage(0);
    assert.equal(image.width, SIZE);
    assert.equal(image.height, SIZE);
    const stats = contentStats(image);
    assert.ok(
        stats.differing > 0.05,
        `only ${(stats.differing * 100).toFixed(1)}% of pixels differ from the background`);
    assert.ok(stats.stddev > 5, `luminance stddev ${stats.stddev}`);
    assert.equal(await page.isVisible('#view-status'), false, 'no status text over a picture');
});

test('a drag changes the frame', async () => {
    const before = await canvasPixels(page);
    const seq = await lastSeq(page);
    const box = await page.locator('#view').boundingBox();
    await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
    await page.mouse.down();
    for (let i = 1; i <= 5; ++i)
        await page.mouse.move(box.x + box.width / 2 + i * 15, box.y + box.height / 2 + i * 4);
    await page.mouse.up();
    const afterImage = await settledImage(seq);
    const diff = meanAbsDiff(before, afterImage);
    assert.ok(diff > CHANGE_THRESHOLD, `mean abs diff ${diff}`);
    const azimuth = await page.evaluate(() => window.obscura.camera.azimuth);
    assert.notEqual(azimuth, 30, 'the camera moved');
});

test('frame acks tell the server how long the browser held each frame', async () => {
    // frame_ack held_ms (decode and draw here): the server's link estimate
    // leaves it out and reports it smoothed, per session, on /metrics.
    const response = await fetch(`${server.url}/metrics`);
    assert.equal(response.status, 200);
    const text = await response.text();
    const held = [...text.matchAll(/^obscura_session_client_held_ms\{[^}]*\} ([0-9.e+-]+)$/gm)]
                     .map((m) => Number(m[1]));
    assert.ok(held.length > 0, 'no obscura_session_client_held_ms sample');
    assert.ok(held.some((v) => v > 0), `client_held_ms ${held}`);
});

test('a transfer-function edit changes the image', async () => {
    const before = await canvasPixels(page);
    let seq = await lastSeq(page);
    await page.selectOption('select[name=tf-preset]', 'grey-ramp');
    const ramp = await settledImage(seq);
    assert.ok(meanAbsDiff(before, ramp) > CHANGE_THRESHOLD, 'preset change');
    // Click in the editor's plot: adds an opaque point.
    seq = await lastSeq(page);
    const points = await page.evaluate(() => window.obscura.tf.points.length);
    const box = await page.locator('.tf-canvas').boundingBox();
    await page.mouse.click(box.x + box.width * 0.45, box.y + 10);
    assert.equal(await page.evaluate(() => window.obscura.tf.points.length), points + 1);
    const edited = await settledImage(seq);
    assert.ok(
        meanAbsDiff(ramp, edited) > CHANGE_THRESHOLD,
        `added point: diff ${meanAbsDiff(ramp, edited)}`);
    assert.equal(
        await page.inputValue('select[name=tf-preset]'), '', 'preset shows Custom after an edit');
});

test('a method change works and its parameter controls are generated', async () => {
    const methods = await page.evaluate(
        () => window.obscura.methods.methods.map(
            (m) => ({name: m.name, params: (m.parameters || []).map((p) => p.name)})));
    const current = await page.inputValue('select[name=method]');
    const other = methods.find((m) => m.name !== current && m.params.length > 0) ||
        methods.find((m) => m.name !== current);
    assert.ok(other, `a second method to switch to: ${JSON.stringify(methods)}`);
    const before = await canvasPixels(page);
    const seq = await lastSeq(page);
    await page.selectOption('select[name=method]', other.name);
    const controls =
        await page.$$eval('.params [data-param]', (e) => e.map((x) => x.dataset.param));
    assert.deepEqual(controls, other.params, 'one control per schema parameter');
    const image = await settledImage(seq);
    assert.ok(contentStats(image).differing > 0.05, 'the new method renders a picture');
    assert.ok(
        meanAbsDiff(before, image) > 0.2,
        `method ${other.name} renders differently from ${current}`);
    assert.equal(await page.locator('.notice.error').count(), 0, 'no error');
});

test('a generated parameter control changes the image', async () => {
    const param = await page.evaluate(() => {
        const m = window.obscura.methods.method;
        const p =
            (m.parameters || [])
                .find(
                    (q) => q.type === 'float' && Number.isFinite(q.min) && Number.isFinite(q.max));
        return p && {name: p.name, value: p.default === p.max ? p.min : p.max};
    });
    assert.ok(param, 'the method has a float parameter with a range');
    const before = await canvasPixels(page);
    const seq = await lastSeq(page);
    await page.fill(`input.num[name="param-${param.name}"]`, String(param.value));
    await page.press(`input.num[name="param-${param.name}"]`, 'Tab');
    const image = await settledImage(seq);
    assert.equal(
        await page.evaluate((n) => window.obscura.methods.toMessage().parameters[n], param.name),
        param.value);
    assert.ok(
        meanAbsDiff(before, image) > CHANGE_THRESHOLD,
        `${param.name}=${param.value}: diff ${meanAbsDiff(before, image)}`);
});

test('window/level narrows the transfer function', async () => {
    const before = await canvasPixels(page);
    const seq = await lastSeq(page);
    const width = Number(await page.inputValue('input.num[name=tf-width]'));
    await page.fill('input.num[name=tf-width]', String(width / 3));
    await page.press('input.num[name=tf-width]', 'Tab');
    const image = await settledImage(seq);
    const window = await page.evaluate(() => window.obscura.tf.window);
    assert.ok(Math.abs(window.hi - window.lo - width / 3) < 1e-6, JSON.stringify(window));
    assert.ok(meanAbsDiff(before, image) > CHANGE_THRESHOLD, 'narrower window, other image');
});

test('every offered encoding decodes (raw via ImageData, jpeg, png)', async () => {
    const encodings =
        await page.$$eval('select[name=encoding] option', (o) => o.map((x) => x.value));
    // h264 too: Chromium on 127.0.0.1 decodes it with WebCodecs (video.test.js).
    assert.deepEqual([...encodings].sort(), ['h264', 'jpeg', 'png', 'raw']);
    for (const encoding of ['raw', 'jpeg', 'png']) {
        const seq = await lastSeq(page);
        await page.selectOption('select[name=encoding]', encoding);
        const image = await settledImage(seq);
        assert.equal(await page.evaluate(() => window.obscura.viewer.last.encoding), encoding);
        assert.ok(contentStats(image).differing > 0.05, `${encoding} frame is not blank`);
    }
    const stats = await page.textContent('.stats');
    assert.match(stats, /latency\s+\d+(\.\d)? ms/, stats);
    assert.match(stats, /render\s+\d+(\.\d)? ms/, stats);
    assert.match(stats, /frame\s+128×128 png final/, stats);
    // Codec, bit rate and decode time for every encoding, not only h264.
    assert.match(stats, /codec\s+png \(createImageBitmap\)\s+\d+\.\d\d Mbit\/s/, stats);
    assert.match(stats, /decode\s+\d+(\.\d)? ms/, stats);
});

test('a server error is displayed to the user', async () => {
    await page.fill('input[name=jpeg_quality]', '150');
    await page.press('input[name=jpeg_quality]', 'Tab');  // commits the edit (change)
    const notice = page.locator('.notice.error[data-field=jpeg_quality]');
    await notice.waitFor({timeout: 10000});
    const text = await notice.textContent();
    assert.match(text, /out_of_range/);
    assert.match(text, /jpeg_quality/);
    assert.equal(await page.getAttribute('input[name=jpeg_quality]', 'aria-invalid'), 'true');
    await notice.locator('button.close').click();
    assert.equal(await page.locator('.notice.error').count(), 0, 'dismissed');
    // The session goes on: a valid value renders again.
    const seq = await lastSeq(page);
    await page.fill('input[name=jpeg_quality]', '90');
    await page.press('input[name=jpeg_quality]', 'Tab');
    await waitForNewFinal(page, seq);
});

test('an undecodable frame is reported, not silently dropped', async () => {
    // Injected where the socket's binary messages enter the client.
    await page.evaluate(() => {
        const c = window.obscura.connection;
        const bytes = new Uint8Array(64);
        bytes.set([79, 66, 83, 88]);  // "OBSX": wrong magic
        c.dispatchEvent(new CustomEvent('frame', {detail: {buffer: bytes.buffer, epoch: c.epoch}}));
    });
    const notice = page.locator('.notice.error', {hasText: 'bad frame'});
    await notice.first().waitFor({timeout: 5000});
    assert.match(await notice.first().textContent(), /not an OBSF frame/);
    await notice.first().locator('button.close').click();
});

test('screenshot downloads a lossless PNG of the viewport size', async () => {
    const download = page.waitForEvent('download', {timeout: 30000});
    await page.click('#shot');
    const file = await download;
    const dir = mkdtempSync(path.join(tmpdir(), 'obscura-shot-'));
    const target = path.join(dir, file.suggestedFilename());
    await file.saveAs(target);
    assert.match(file.suggestedFilename(), /\.png$/);
    const png = decodePng(readFileSync(target));
    assert.equal(png.width, SIZE);
    assert.equal(png.height, SIZE);
    const info = await page.evaluate(() => window.obscura.screenshot.last);
    assert.ok(info.hasChecksum, 'screenshot frames carry a checksum');
    assert.equal(crc32(png.rgba), info.checksum, 'decoded pixels match the server checksum');
    const stats = contentStats({data: png.rgba});
    assert.ok(stats.differing > 0.05, 'screenshot is not blank');
});

test('after a dropped connection the session resumes with the same state', async () => {
    // Two finals of one state differ a little (the server jitters its rays per
    // frame): measure that noise here, as the tolerance.
    let seq = await lastSeq(page);
    await page.evaluate(() => window.obscura.markDirty('camera'));
    const first = await settledImage(seq);
    seq = await lastSeq(page);
    await page.evaluate(() => window.obscura.markDirty('camera'));
    const before = await settledImage(seq);
    const noise = meanAbsDiff(first, before);
    const framesBefore = await page.evaluate(() => window.obscura.stats.framesShown);
    await page.evaluate(() => window.obscura.connection.dropForTest());
    await page.waitForFunction(
        () => document.getElementById('conn').textContent !== 'connected', null, {timeout: 10000});
    await page.waitForFunction(
        () => document.getElementById('conn').textContent === 'connected', null, {timeout: 30000});
    await page.waitForFunction(
        () => window.obscura.dataset && window.obscura.settled(), null,
        {timeout: 60000, polling: 50});
    assert.ok(
        (await page.evaluate(() => window.obscura.stats.framesShown)) > framesBefore,
        'frames of the new session are shown');
    const after = await canvasPixels(page);
    // Same state re-sent: the image matches within the frame-to-frame noise
    // (a default camera or transfer function would differ by far more).
    const diff = meanAbsDiff(before, after);
    assert.ok(
        diff <= Math.max(1.0, 3 * noise), `resumed frame differs by ${diff} (noise ${noise})`);
    assert.deepEqual(
        await page.$$eval('.notice.error', (n) => n.map((x) => x.textContent)), [],
        'resume sends nothing the server refuses');
});

test('keyboard shortcuts orbit and reset the view; the light widget relights', async () => {
    await page.focus('#view');
    let seq = await lastSeq(page);
    const start = await page.evaluate(() => window.obscura.camera.azimuth);
    await page.keyboard.press('ArrowLeft');
    assert.equal(await page.evaluate(() => window.obscura.camera.azimuth), start + 5);
    await page.keyboard.press('r');
    assert.deepEqual(
        await page.evaluate(() => [window.obscura.camera.azimuth, window.obscura.camera.elevation]),
        [30, 20]);
    const reset = await settledImage(seq);
    seq = await lastSeq(page);
    // Light from the upper left instead of the headlight.
    await page.locator('.light-sphere').click({position: {x: 18, y: 24}});  // of 120x120
    const direction = await page.evaluate(() => window.obscura.light.toMessage().direction);
    assert.ok(direction[0] > 0.4 && direction[1] < -0.4, `direction ${direction}`);
    const relit = await settledImage(seq);
    const method = await page.inputValue('select[name=method]');
    assert.ok(
        meanAbsDiff(reset, relit) > CHANGE_THRESHOLD,
        `relit image (${method}) differs by ${meanAbsDiff(reset, relit)}`);
});

test('touch: a pinch zooms', async () => {
    const cdp = await page.context().newCDPSession(page);
    const box = await page.locator('#view').boundingBox();
    const cx = box.x + box.width / 2;
    const cy = box.y + box.height / 2;
    const before = await page.evaluate(() => window.obscura.camera.distance);
    const touch = (type, spread) => cdp.send('Input.dispatchTouchEvent', {
        type,
        touchPoints: type === 'touchEnd' ?
            [] :
            [{x: cx - spread, y: cy, id: 1}, {x: cx + spread, y: cy, id: 2}]
    });
    await touch('touchStart', 10);
    for (const spread of [15, 20, 25, 30, 40]) await touch('touchMove', spread);
    await touch('touchEnd', 0);
    const after = await page.evaluate(() => window.obscura.camera.distance);
    assert.ok(after < before * 0.5, `pinch out zooms in: ${before} -> ${after}`);
});

test('Alt+click picks the voxel under the cursor', async () => {
    const box = await page.locator('#view').boundingBox();
    await page.keyboard.down('Alt');
    await page.mouse.click(box.x + box.width / 2, box.y + box.height / 2);
    await page.keyboard.up('Alt');
    const note = page.locator('.notice.note', {hasText: 'Pick:'});
    const error = page.locator('.notice.error');
    await Promise.race(
        [note.first().waitFor({timeout: 10000}), error.first().waitFor({timeout: 10000})]);
    assert.deepEqual(await page.$$eval('.notice.error', (n) => n.map((x) => x.textContent)), []);
    assert.match(await note.first().textContent(), /Pick: value \S+ at voxel \[\d+, \d+, \d+\]/);
});

test('a second page watches the session through the share link', async () => {
    await page.click('#share');
    const link = await page.locator('.notice.note', {hasText: 'Viewer link'}).first().textContent();
    const url = /(http:\/\/\S+\?join=[^\s×]+)/.exec(link)?.[1];
    assert.ok(url, link);
    const watcher = await page.context().newPage();
    watcher.on('pageerror', (e) => pageErrors.push(`watcher: ${e.message}`));
    await watcher.goto(`${url}&size=${SIZE}x${SIZE}`);
    await watcher.waitForFunction(
        () => window.obscura?.watching && document.getElementById('panel').inert, null,
        {timeout: 30000});
    // Frames reach the watcher when the owner renders.
    const owner = await page.evaluate(() => window.obscura.stats.framesShown);
    const seq = await lastSeq(page);
    const box = await page.locator('#view').boundingBox();
    await page.mouse.move(box.x + 40, box.y + 64);
    await page.mouse.down();
    await page.mouse.move(box.x + 90, box.y + 60, {steps: 4});
    await page.mouse.up();
    const ownerImage = await settledImage(seq);
    assert.ok((await page.evaluate(() => window.obscura.stats.framesShown)) > owner);
    await watcher.waitForFunction(
        () => window.obscura.viewer.last && (window.obscura.viewer.last.flags & 2), null,
        {timeout: 30000, polling: 50});
    await watcher.waitForTimeout(300);  // the owner's final frame is the last one sent
    const watched = await canvasPixels(watcher);
    assert.ok(contentStats(watched).differing > 0.05, 'the watcher shows a picture');
    assert.ok(
        meanAbsDiff(ownerImage, watched) < 1.0,
        `watcher sees the owner's frame (diff ${meanAbsDiff(ownerImage, watched)})`);
    assert.deepEqual(
        await watcher.$$eval('.notice.error', (n) => n.map((x) => x.textContent)), [],
        'the watcher sends nothing refused');
    await watcher.close();
});

test('upload (when the server offers it)', async (t) => {
    const features =
        await page.evaluate(() => window.obscura.connection.welcome.capabilities.features || []);
    if (!features.includes('upload')) {
        t.skip('server does not list the upload feature');
        return;
    }
    // A tiny NRRD volume: 8^3 uint8 ramp.
    const dir = mkdtempSync(path.join(tmpdir(), 'obscura-up-'));
    const voxels = Buffer.alloc(512);
    for (let i = 0; i < 512; ++i) voxels[i] = (i * 7) & 255;
    const header = 'NRRD0004\ntype: uint8\ndimension: 3\nsizes: 8 8 8\nencoding: raw\n\n';
    const file = path.join(dir, 'ramp.nrrd');
    writeFileSync(file, Buffer.concat([Buffer.from(header, 'latin1'), voxels]));
    await page.setInputFiles('input[name=upload-file]', file);
    await page.fill('input[name=upload-name]', 'web-test-ramp');
    const before = await page.evaluate(() => window.obscura.dataset.id);
    await page.click('.upload button');
    // The client opens the new catalog entry once upload_complete arrives.
    await page.waitForFunction(
        (old) => window.obscura.dataset && window.obscura.dataset.id !== old, before,
        {timeout: 30000});
    const opened = await page.evaluate(() => window.obscura.dataset);
    assert.deepEqual(opened.dims, [8, 8, 8]);
    await page.waitForFunction(
        (id) => [...document.querySelectorAll('select[name=dataset] option')].some(
            (o) => o.value === id),
        opened.id, {timeout: 10000});
    await page.waitForFunction(() => window.obscura.settled(), null, {timeout: 60000});
    assert.ok(
        contentStats(await canvasPixels(page)).differing > 0.01, 'the uploaded volume renders');
    assert.deepEqual(
        await page.$$eval('.notice.error', (n) => n.map((x) => x.textContent)), [], 'no error');
});

test('no uncaught page errors', () => {
    assert.deepEqual(pageErrors, []);
});
