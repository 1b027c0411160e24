// H.264 frames in a real browser (PROTOCOL.md section 5.1): headless
// Chromium on http://127.0.0.1 (a secure context, so WebCodecs is there)
// against a real obscura-server. The page must find VideoDecoder support,
// list h264 in hello, decode the interactive stream (a keyframe first, no
// decode errors) and show on its canvas the frame of the newest input: the
// last h264 frame of a drag looks like the lossless still of the same state
// that follows it, and unlike the still from before the drag.

import assert from 'node:assert/strict';
import {after, before, test} from 'node:test';

import {canvasPixels, contentStats, lastSeq, launchBrowser, meanAbsDiff, startServer, waitForNewFinal} from './harness.js';

const SIZE = 160;

let server;
let browser;
let page;
const pageErrors = [];

before(async () => {
    server = await startServer();
    browser = await launchBrowser();
    page = await (await browser.newContext({viewport: {width: 900, height: 640}})).newPage();
    page.on('pageerror', (e) => pageErrors.push(e.message));
    page.on('console', (m) => m.type() === 'error' && pageErrors.push(m.text()));
    await page.goto(`${server.url}/?size=${SIZE}x${SIZE}&dataset=demo:phantom&encoding=h264` +
                    '&method=emission-absorption');
});

after(async () => {
    await browser?.close();
    await server?.stop();
});

test('the page decodes h264 with WebCodecs and offers it', async () => {
    await page.waitForFunction(
        () => document.getElementById('conn').textContent === 'connected', null, {timeout: 30000});
    assert.equal(await page.evaluate(() => window.obscura.h264), true,
                 'VideoDecoder.isConfigSupported(avc1) on http://127.0.0.1');
    const offered = await page.$$eval('select[name=encoding] option', (o) => o.map((x) => x.value));
    assert.ok(offered.includes('h264'), `encodings offered: ${offered}`);
    assert.equal(await page.inputValue('select[name=encoding]'), 'h264');
    await waitForNewFinal(page, 0);
});

test('a drag streams h264 and the canvas shows the newest input', async () => {
    const before = await canvasPixels(page);
    // Every shown frame's header, and the canvas right after the last h264 one.
    await page.evaluate(() => {
        window.videoLog = {shown: [], errors: [], lastVideo: null};
        const s = window.obscura.stats;
        if (s.element.hidden) s.toggle();
        const v = window.obscura.viewer;
        v.addEventListener('frameshown', (e) => {
            const h = e.detail.header;
            window.videoLog.shown.push({encoding: h.encoding, flags: h.flags, seq: h.inputSeq});
            if (h.encoding !== 'h264') return;
            const c = document.getElementById('view');
            window.videoLog.lastVideo = {
                seq: h.inputSeq,
                // The page's own frameshown handler ran first: the overlay shows this frame.
                stats: window.obscura.stats.element.textContent,
                data: Array.from(c.getContext('2d').getImageData(0, 0, c.width, c.height).data)
            };
        });
        v.addEventListener('frameerror', (e) => window.videoLog.errors.push(e.detail.message));
    });
    const box = await page.locator('#view').boundingBox();
    await page.mouse.move(box.x + box.width / 2, box.y + box.height / 2);
    await page.mouse.down();
    for (let i = 1; i <= 12; ++i) {
        await page.mouse.move(box.x + box.width / 2 + 12 * i, box.y + box.height / 2, {steps: 1});
        await page.waitForTimeout(60);
    }
    // Held still after the last move: the frame of that input comes.
    const newest = await lastSeq(page);
    await page.waitForFunction(
        (seq) => window.videoLog.lastVideo && window.videoLog.lastVideo.seq >= seq, newest,
        {timeout: 60000, polling: 50});
    const lastVideo = await page.evaluate(() => window.videoLog.lastVideo);
    await page.mouse.up();
    await waitForNewFinal(page, newest - 1);
    const still = await canvasPixels(page);
    const log = await page.evaluate(() => window.videoLog);

    assert.deepEqual(log.errors, []);
    const video = log.shown.filter((f) => f.encoding === 'h264');
    assert.ok(video.length >= 3, `h264 frames shown: ${JSON.stringify(log.shown)}`);
    assert.equal(await page.evaluate(() => window.obscura.viewer.video.firstWasKeyframe), true,
                 'the session\'s stream started with a keyframe');
    assert.ok(video.some((f) => !(f.flags & (1 << 6))), 'delta frames decode too');  // keyframe flag
    assert.equal(log.shown.at(-1).encoding, 'png', 'the idle still is lossless');

    const shown = {width: still.width, height: still.height, data: lastVideo.data};
    assert.ok(contentStats(shown).differing > 0.05, 'the video frame is not blank');
    const toStill = meanAbsDiff(shown, still);
    const toBefore = meanAbsDiff(shown, before);
    // Interactive frames are drawn at half resolution and lossy: close to
    // the still of the same camera, far from the picture before the drag.
    assert.ok(toStill < 10, `video frame vs still of the same input: ${toStill}`);
    assert.ok(toBefore > 2 * toStill, `vs the picture before the drag ${toBefore}, ` +
                                          `vs the still ${toStill}`);
    // While an h264 frame was on the canvas.
    const stats = lastVideo.stats;
    assert.match(stats, /codec\s+h264 \(WebCodecs\)\s+\d+\.\d\d Mbit\/s/, stats);
    assert.match(stats, /decode\s+\d+(\.\d)? ms/, stats);
    assert.deepEqual(pageErrors, []);
});
