// First run, as a new user meets it: the page opened without any URL
// parameter on a server started as deploy/run.sh starts it (demo volumes
// only). The first view is the CT demo with the server's CT preset and the
// first-view method; the presets shown are the server's (list_presets);
// fps is the rate of frames received; the last dataset, method and
// transfer function come back after a reload, and a gone dataset falls
// back cleanly. Tests run in order on one page (one localStorage).
//
// OBSCURA_SAVE_DOCS_IMAGES=1 also saves the first view as
// docs/images/first-view.png (the README's picture); otherwise it goes to
// a temporary folder, so a test run leaves the source tree alone.

import assert from 'node:assert/strict';
import {mkdtempSync} from 'node:fs';
import {tmpdir} from 'node:os';
import path from 'node:path';
import {after, before, test} from 'node:test';

import {canvasPixels, contentStats, lastSeq, launchBrowser, meanAbsDiff, SOURCE_ROOT, startServer, waitForNewFinal} from './harness.js';

// deploy/run.sh's first view: the window size a laptop browser gives it.
const PAGE = {
    width: 1280,
    height: 800
};
const FIRST_DATASET = 'demo:chest-ct';
const FIRST_PRESET = 'ct-skin-bone';
const FIRST_METHOD = 'dsat3d';
const RENDER_TIMEOUT = 240000;  // a large first frame on llvmpipe

let server;
let browser;
let page;
const pageErrors = [];

before(async () => {
    server = await startServer();
    browser = await launchBrowser();
    const context = await browser.newContext({viewport: PAGE});
    page = await context.newPage();
    page.on('pageerror', (e) => pageErrors.push(e.message));
    page.on('console', (m) => m.type() === 'error' && pageErrors.push(m.text()));
    await page.goto(`${server.url}/`);
});

after(async () => {
    await browser?.close();
    await server?.stop();
});

const select = (name) => page.inputValue(`select[name=${name}]`);

async function settled(afterSeq = 0) { await waitForNewFinal(page, afterSeq, RENDER_TIMEOUT); }

// The server's presets, asked by a second client of our own on the page's
// origin: hello, then list_presets.
async function serverPresets() {
    return page.evaluate(
        () => new Promise((resolve, reject) => {
            const ws = new WebSocket(`ws://${location.host}/ws`);
            ws.onerror = () => reject(new Error('socket error'));
            ws.onopen = () => ws.send(JSON.stringify(
                {type: 'hello', seq: 1, protocol_version: 1, min_protocol_version: 1}));
            ws.onmessage = (e) => {
                if (typeof e.data !== 'string') return;
                const m = JSON.parse(e.data);
                if (m.type === 'welcome') ws.send(JSON.stringify({type: 'list_presets', seq: 2}));
                if (m.type === 'presets') {
                    ws.close();
                    resolve(m.presets);
                }
                if (m.type === 'error') reject(new Error(`${m.code}: ${m.message}`));
            };
        }));
}

test('the first view is the CT demo with the CT preset and the first-view method', async () => {
    await settled();
    const shown = await page.evaluate(() => window.obscura.dataset.id);
    assert.equal(shown, FIRST_DATASET, 'the first dataset');
    assert.equal(await select('tf-preset'), FIRST_PRESET, 'the server\'s CT preset is shown');
    assert.equal(await select('method'), FIRST_METHOD, 'the first-view method');
    // A translucent body over bright bone, not an opaque cube: a dark
    // background, and bone-coloured (bright, warm) pixels inside.
    const image = await canvasPixels(page);
    const stats = contentStats(image);
    assert.ok(
        stats.differing > 0.15 && stats.differing < 0.9,
        `${(stats.differing * 100).toFixed(1)}% of pixels differ from the background`);
    let bone = 0;
    const {data} = image;
    for (let i = 0; i < data.length; i += 4)
        if (data[i] > 150 && data[i] >= data[i + 2] + 10) ++bone;
    const boneShare = bone / (data.length / 4);
    assert.ok(boneShare > 0.01, `bone-coloured pixels: ${(boneShare * 100).toFixed(2)}%`);
    const dir = process.env.OBSCURA_SAVE_DOCS_IMAGES === '1' ?
        path.join(SOURCE_ROOT, 'docs/images') :
        mkdtempSync(path.join(tmpdir(), 'obscura-first-view-'));
    // Without the stats overlay: once the frames have stopped it reads fps 0,
    // true but not what this picture is about.
    await page.evaluate(() => window.obscura.stats.toggle());
    await page.screenshot({path: path.join(dir, 'first-view.png')});
    await page.evaluate(() => window.obscura.stats.toggle());
});

test('the presets shown are the server\'s (list_presets)', async () => {
    const presets = await serverPresets();
    const names = presets.map((p) => p.name);
    const options = await page.$$eval(
        'select[name=tf-preset] option', (o) => o.map((x) => x.value).filter((v) => v));
    assert.deepEqual(options, names, 'the menu lists exactly the server\'s presets, in order');
    assert.ok(names.includes(FIRST_PRESET));
    // What the editor sends for the preset is the server's own function.
    const sent = await page.evaluate(() => window.obscura.tf.toMessage());
    const preset = presets.find((p) => p.name === FIRST_PRESET).transfer_function;
    assert.equal(sent.domain, preset.domain);
    assert.equal(sent.points.length, preset.points.length);
    sent.points.forEach((p, i) => {
        assert.ok(Math.abs(p.value - preset.points[i].value) < 1e-3, `point ${i} value`);
        p.rgba.forEach(
            (c, k) => assert.ok(
                Math.abs(c - preset.points[i].rgba[k]) < 2e-3,
                `point ${i} rgba[${k}] ${c} vs ${preset.points[i].rgba[k]}`));
    });
});

test('fps is the rate of frames received, never 0 while frames arrive', async () => {
    // Frames in bursts a little over a second apart (an orbit step, its
    // interactive and final frames), as a slow renderer delivers them; the
    // overlay is read between the bursts, as a user would see it.
    await page.evaluate(() => {
        window.lastFrameAt = NaN;
        window.obscura.viewer.addEventListener(
            'frameheader', () => (window.lastFrameAt = performance.now()));
    });
    await page.locator('#view').focus();
    const samples = [];
    for (let step = 0; step < 6; ++step) {
        await page.keyboard.press('ArrowLeft');
        for (let k = 0; k < 6; ++k) {
            await page.waitForTimeout(200);
            samples.push(await page.evaluate(
                () => ({
                    sinceFrame: performance.now() - window.lastFrameAt,
                    fps: Number(
                        /fps\s+([\d.]+)/.exec(document.querySelector('.stats').textContent)?.[1]),
                })));
        }
    }
    const arriving = samples.filter((s) => s.sinceFrame < 1500);
    assert.ok(arriving.length >= 10, `frames arrived at only ${arriving.length} samples`);
    const zero = arriving.filter((s) => !(s.fps > 0));
    assert.equal(zero.length, 0, `fps read 0 while frames arrived: ${JSON.stringify(zero)}`);
    // And it stops when they do.
    await page.waitForFunction(
        () => window.obscura.settled(), null, {timeout: RENDER_TIMEOUT, polling: 100});
    await page.waitForFunction(
        () => performance.now() - window.lastFrameAt > 6000, null, {timeout: 60000, polling: 250});
    const idle = await page.evaluate(
        () => Number(/fps\s+([\d.]+)/.exec(document.querySelector('.stats').textContent)?.[1]));
    assert.equal(idle, 0, 'fps once frames stopped');
});

test('the dataset, method and transfer function persist across a reload', async () => {
    let seq = await lastSeq(page);
    await page.selectOption('select[name=dataset]', 'demo:phantom');
    await page.click('button:text-is("Open")');
    await page.waitForFunction(
        () => window.obscura.dataset?.id === 'demo:phantom', null, {timeout: RENDER_TIMEOUT});
    await settled(seq);
    seq = await lastSeq(page);
    await page.selectOption('select[name=method]', 'phong');
    await page.selectOption('select[name=tf-preset]', 'mri-brain');
    // An edit on top: the remembered function is the edited one.
    const box = await page.locator('.tf-canvas').boundingBox();
    await page.mouse.click(box.x + box.width * 0.8, box.y + 20);
    await settled(seq);
    const beforeTf = await page.evaluate(() => window.obscura.tf.toMessage());
    const beforeImage = await canvasPixels(page);

    await page.reload();
    await settled();
    assert.equal(await page.evaluate(() => window.obscura.dataset.id), 'demo:phantom');
    assert.equal(await select('method'), 'phong');
    assert.equal(await select('tf-preset'), '', 'an edited function is Custom again');
    assert.deepEqual(await page.evaluate(() => window.obscura.tf.toMessage()), beforeTf);
    const diff = meanAbsDiff(beforeImage, await canvasPixels(page));
    assert.ok(diff < 2, `the same picture after the reload: mean abs diff ${diff}`);
});

test('a remembered dataset that is gone falls back to the first view', async () => {
    await page.evaluate(() => {
        const last = JSON.parse(localStorage.getItem('obscura-last-session'));
        last.dataset = 'demo:gone-since';
        last.tf.dataset = 'demo:gone-since';
        localStorage.setItem('obscura-last-session', JSON.stringify(last));
    });
    await page.reload();
    // A note, not an error (notes fade: read it as it comes).
    await page.waitForFunction(
        () => document.getElementById('notices').textContent.includes('demo:gone-since, is gone'),
        null, {timeout: 60000, polling: 50});
    await settled();
    assert.equal(await page.evaluate(() => window.obscura.dataset.id), FIRST_DATASET);
    assert.equal(await select('tf-preset'), FIRST_PRESET, 'the server\'s preset, not the old one');
    assert.equal(await select('method'), 'phong', 'the method is still remembered');
    assert.equal(await page.locator('#notices .error').count(), 0, 'no error shown');
});

test('no uncaught page errors', () => {
    assert.deepEqual(pageErrors, []);
});
