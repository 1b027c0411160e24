// Time to the first frame and to full detail of a large volume, measured in
// the web client: a real obscura-server on loopback, headless Chromium, the
// page served at /, the volume opened by its URL parameter (issue 17,
// docs/large-volumes.md "Through the web client"). A benchmark, not a test.
//
//   node tests/web/bench-large-volume.js --data DIR --dataset NAME
//        [--budget-mb 2048] [--size 512] [--runs 3] [--method phong]
//        [--bricked-threshold-mb MB]
//
// DIR holds the volume (obscura-genvolume --preset 1.5g --out DIR/v.nrrd).
// A first server builds its pyramid into DIR/pyramids; then every run
// starts a fresh server, so nothing is loaded, and times from the moment
// the page sends open_dataset to the first frame it shows and to the first
// final frame it shows (complete at the level the image needs).

import {mkdtempSync, writeFileSync} from 'node:fs';
import {tmpdir} from 'node:os';
import path from 'node:path';
import {parseArgs} from 'node:util';

import {FrameFlags} from '../../client/web/js/protocol.js';

import {launchBrowser, startServer} from './harness.js';

const {values: args} = parseArgs({
    options: {
        data: {type: 'string'},
        dataset: {type: 'string'},
        'budget-mb': {type: 'string', default: '2048'},
        size: {type: 'string', default: '512'},
        runs: {type: 'string', default: '3'},
        method: {type: 'string', default: 'phong'},
        'timeout-s': {type: 'string', default: '600'},
        'bricked-threshold-mb': {type: 'string'},
    },
});
if (!args.data || !args.dataset) {
    console.error('usage: bench-large-volume.js --data DIR --dataset NAME [--budget-mb MB] ' +
                  '[--size PX] [--runs N] [--method NAME]');
    process.exit(2);
}
const timeoutMs = Number(args['timeout-s']) * 1000;

// Records, in the page's clock, when open_dataset leaves and when each frame
// is shown (the viewer's frameshown event), before the page's own scripts run.
function recordTimes() {
    window.__bench = {openedAt: null, frames: []};
    const send = WebSocket.prototype.send;
    WebSocket.prototype.send = function(data) {
        if (typeof data === 'string' && window.__bench.openedAt === null &&
            data.includes('"open_dataset"'))
            window.__bench.openedAt = performance.now();
        return send.call(this, data);
    };
    const attach = setInterval(() => {
        if (!window.obscura?.viewer) return;
        clearInterval(attach);
        window.obscura.viewer.addEventListener('frameshown', (e) => {
            const h = e.detail.header;
            window.__bench.frames.push({at: e.detail.shownAt, flags: h.flags, width: h.width});
        });
    }, 2);
}

const FINAL = FrameFlags.FINAL;

async function measure(browser, server) {
    const page = await browser.newPage({viewport: {width: 1200, height: 900}});
    await page.addInitScript(recordTimes);
    const url = `${server.url}/?size=${args.size}x${args.size}` +
        `&dataset=${encodeURIComponent(args.dataset)}&method=${args.method}&encoding=jpeg`;
    await page.goto(url);
    await page.waitForFunction(
        (final) => window.__bench.frames.some((f) => f.flags & final), FINAL,
        {timeout: timeoutMs, polling: 20});
    const times = await page.evaluate(() => window.__bench);
    await page.close();
    const first = times.frames[0];
    const full = times.frames.find((f) => f.flags & FINAL);
    return {
        firstS: (first.at - times.openedAt) / 1000,
        fullS: (full.at - times.openedAt) / 1000,
        framesBeforeFull: times.frames.indexOf(full),
    };
}

const dir = mkdtempSync(path.join(tmpdir(), 'obscura-bench-large-'));
const config = path.join(dir, 'config.json');
writeFileSync(config, JSON.stringify({
    gpu_memory_budget_mb: Number(args['budget-mb']),
    pyramid_cache_dir: path.join(args.data, 'pyramids'),
    ...(args['bricked-threshold-mb'] ?
            {bricked_threshold_mb: Number(args['bricked-threshold-mb'])} :
            {}),
}));
const serverArgs = ['--data', args.data, '--config', config];
const browser = await launchBrowser();
try {
    // The pyramid, once: a cached one is verified, a missing one built.
    let server = await startServer(serverArgs);
    try {
        const warm = await measure(browser, server);
        console.log(`warm-up (builds the pyramid if missing): full detail in ${
            warm.fullS.toFixed(2)} s`);
    } finally {
        await server.stop();
    }
    for (let run = 1; run <= Number(args.runs); ++run) {
        server = await startServer(serverArgs);
        try {
            const r = await measure(browser, server);
            console.log(`run ${run}: first_frame_s=${r.firstS.toFixed(2)} full_detail_s=${
                r.fullS.toFixed(2)} frames_before_full=${r.framesBeforeFull}`);
        } finally {
            await server.stop();
        }
    }
} finally {
    await browser.close();
}
