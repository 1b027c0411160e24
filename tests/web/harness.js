// Test harness: a real obscura-server child process on loopback (port 0 and
// --port-file) and a real headless Chromium driven by playwright-core, plus
// helpers to read the viewer canvas and decode PNG files.

import {spawn} from 'node:child_process';
import {existsSync, mkdtempSync, readFileSync, rmSync} from 'node:fs';
import {tmpdir} from 'node:os';
import path from 'node:path';
import {fileURLToPath} from 'node:url';
import {inflateSync} from 'node:zlib';
import {chromium} from 'playwright-core';

const here = path.dirname(fileURLToPath(import.meta.url));
export const SOURCE_ROOT = path.resolve(here, '../..');
export const WEB_ROOT = path.join(SOURCE_ROOT, 'client/web');
export const CHROMIUM = process.env.OBSCURA_CHROMIUM || '/usr/bin/chromium';

const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

export function serverBinary() {
    const candidates =
        [process.env.OBSCURA_SERVER_BINARY, path.join(SOURCE_ROOT, 'build/bin/obscura-server')];
    const found = candidates.find((p) => p && existsSync(p));
    if (!found) throw new Error('obscura-server not found: set OBSCURA_SERVER_BINARY');
    return found;
}

// Starts obscura-server; resolves {url, port, stop(), log()}.
export async function startServer(extraArgs = []) {
    const dir = mkdtempSync(path.join(tmpdir(), 'obscura-web-'));
    const portFile = path.join(dir, 'port');
    const child = spawn(
        serverBinary(),
        [
            '--port', '0', '--port-file', portFile, '--web-root', WEB_ROOT,
            ...(extraArgs.includes('--log-level') ? [] : ['--log-level', 'warn']), ...extraArgs
        ],
        {stdio: ['ignore', 'pipe', 'pipe']});
    let output = '';
    child.stdout.on('data', (d) => (output += d));
    child.stderr.on('data', (d) => (output += d));
    let exited = null;
    child.on('exit', (code, signal) => (exited = {code, signal}));
    const deadline = Date.now() + 60000;
    const readPort = () =>
        (existsSync(portFile) ? Number(readFileSync(portFile, 'utf8').trim()) : 0);
    while (!(readPort() > 0)) {
        if (exited) throw new Error(`obscura-server exited (${JSON.stringify(exited)}): ${output}`);
        if (Date.now() > deadline) {
            child.kill('SIGKILL');
            throw new Error(`obscura-server did not start: ${output}`);
        }
        await sleep(50);
    }
    const port = readPort();
    return {
        port,
        url: `http://127.0.0.1:${port}`,
        log: () => output,
        get exited() { return exited; },
        async stop() {
            if (!exited) {
                child.kill('SIGTERM');
                for (let i = 0; i < 100 && !exited; ++i) await sleep(50);
                if (!exited) child.kill('SIGKILL');
            }
            rmSync(dir, {recursive: true, force: true});
        },
    };
}

export async function launchBrowser() {
    return chromium.launch({
        executablePath: CHROMIUM,
        headless: true,
        // Without the background-networking flags Chromium stalls on a closed network.
        args: [
            '--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
            '--disable-background-networking', '--disable-component-update', '--disable-sync'
        ],
    });
}

// Canvas pixels as {width, height, data: Uint8Array RGBA}.
export async function canvasPixels(page) {
    const {width, height, bytes} = await page.evaluate(() => {
        const c = document.getElementById('view');
        const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
        let s = '';
        for (let i = 0; i < d.length; i += 0x8000)
            s += String.fromCharCode.apply(null, d.subarray(i, i + 0x8000));
        return {width: c.width, height: c.height, bytes: btoa(s)};
    });
    return {width, height, data: new Uint8Array(Buffer.from(bytes, 'base64'))};
}

// Fraction of pixels that differ from the top-left one by more than 8 (any
// channel), and the standard deviation of the luminance.
export function contentStats({data}) {
    const n = data.length / 4;
    let differing = 0;
    let sum = 0;
    let sum2 = 0;
    for (let i = 0; i < n; ++i) {
        const o = i * 4;
        if (Math.abs(data[o] - data[0]) > 8 || Math.abs(data[o + 1] - data[1]) > 8 ||
            Math.abs(data[o + 2] - data[2]) > 8)
            ++differing;
        const y = 0.299 * data[o] + 0.587 * data[o + 1] + 0.114 * data[o + 2];
        sum += y;
        sum2 += y * y;
    }
    const mean = sum / n;
    return {differing: differing / n, stddev: Math.sqrt(Math.max(0, sum2 / n - mean * mean))};
}

// Mean absolute difference per channel (RGB) of two equally sized images.
export function meanAbsDiff(a, b) {
    if (a.data.length !== b.data.length) throw new Error('images differ in size');
    let sum = 0;
    for (let i = 0; i < a.data.length; i += 4)
        for (let c = 0; c < 3; ++c) sum += Math.abs(a.data[i + c] - b.data[i + c]);
    return sum / ((a.data.length / 4) * 3);
}

// Waits until the canvas shows a final frame of an input sent after
// `afterSeq` (the app's lastRenderSeq before the action).
export async function waitForNewFinal(page, afterSeq, timeout = 60000) {
    await page.waitForFunction(
        (seq) => window.obscura.connection.lastRenderSeq > seq && window.obscura.settled(),
        afterSeq, {timeout, polling: 50});
    // The flush that follows an input may still be pending: settle twice.
    await page.waitForTimeout(50);
    await page.waitForFunction(() => window.obscura.settled(), null, {timeout, polling: 50});
}

export async function lastSeq(page) {
    return page.evaluate(() => window.obscura.connection.lastRenderSeq);
}

// Minimal PNG decoder (8-bit RGB/RGBA, non-interlaced): enough to check a
// screenshot the server encoded. Returns {width, height, rgba}.
export function decodePng(buffer) {
    const sig = [137, 80, 78, 71, 13, 10, 26, 10];
    sig.forEach((b, i) => {
        if (buffer[i] !== b) throw new Error('not a PNG file');
    });
    let offset = 8;
    let width = 0;
    let height = 0;
    let colorType = 0;
    const idat = [];
    while (offset < buffer.length) {
        const length = buffer.readUInt32BE(offset);
        const type = buffer.toString('latin1', offset + 4, offset + 8);
        const body = buffer.subarray(offset + 8, offset + 8 + length);
        if (type === 'IHDR') {
            width = body.readUInt32BE(0);
            height = body.readUInt32BE(4);
            if (body[8] !== 8 || body[12] !== 0) throw new Error('only 8-bit non-interlaced PNG');
            colorType = body[9];
        } else if (type === 'IDAT')
            idat.push(body);
        else if (type === 'IEND')
            break;
        offset += 12 + length;
    }
    const channels = {2: 3, 6: 4}[colorType];
    if (!channels) throw new Error(`PNG colour type ${colorType} not handled`);
    const raw = inflateSync(Buffer.concat(idat));
    const stride = width * channels;
    const out = new Uint8Array(width * height * channels);
    for (let y = 0; y < height; ++y) {
        const filter = raw[y * (stride + 1)];
        const line = raw.subarray(y * (stride + 1) + 1, (y + 1) * (stride + 1));
        for (let x = 0; x < stride; ++x) {
            const a = x >= channels ? out[y * stride + x - channels] : 0;
            const b = y > 0 ? out[(y - 1) * stride + x] : 0;
            const c = x >= channels && y > 0 ? out[(y - 1) * stride + x - channels] : 0;
            let v = line[x];
            if (filter === 1)
                v += a;
            else if (filter === 2)
                v += b;
            else if (filter === 3)
                v += (a + b) >> 1;
            else if (filter === 4) {
                const p = a + b - c;
                const pa = Math.abs(p - a);
                const pb = Math.abs(p - b);
                const pc = Math.abs(p - c);
                v += pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
            }
            out[y * stride + x] = v & 255;
        }
    }
    let rgba = out;
    if (channels === 3) {
        rgba = new Uint8Array(width * height * 4);
        for (let i = 0; i < width * height; ++i) {
            rgba.set(out.subarray(i * 3, i * 3 + 3), i * 4);
            rgba[i * 4 + 3] = 255;
        }
    }
    return {width, height, rgba};
}
