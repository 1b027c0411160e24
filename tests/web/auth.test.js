// The web client against a server that requires a token (--auth-token):
// the right token (URL parameter) gets a picture, a wrong one (typed into
// the prompt) gets the server's refusal shown on the page.

import assert from 'node:assert/strict';
import {after, before, test} from 'node:test';

import {canvasPixels, contentStats, launchBrowser, startServer} from './harness.js';

const TOKEN = 'web-test-token';
let server;
let browser;

before(async () => {
    server = await startServer(['--auth-token', TOKEN]);
    browser = await launchBrowser();
});

after(async () => {
    await browser?.close();
    await server?.stop();
});

test('the right token connects and renders', async () => {
    const page = await browser.newPage();
    await page.goto(`${server.url}/?size=64x64&dataset=demo:phantom&token=${TOKEN}`);
    await page.waitForFunction(
        () => window.obscura?.connection.welcome?.auth_required === true, null, {timeout: 30000});
    await page.waitForFunction(
        () => window.obscura.dataset && window.obscura.settled(), null,
        {timeout: 60000, polling: 50});
    assert.ok(contentStats(await canvasPixels(page)).differing > 0.05, 'a picture');
    await page.close();
});

test('a wrong token is refused and the refusal is shown', async () => {
    const page = await browser.newPage();
    let prompted = 0;
    page.on('dialog', (d) => {
        ++prompted;
        d.accept('not-the-token');
    });
    await page.goto(`${server.url}/?size=64x64&dataset=demo:phantom`);
    const notice = page.locator('.notice.error[data-code=unauthorized]');
    await notice.first().waitFor({timeout: 30000});
    assert.ok(prompted >= 1, 'the page asked for a token');
    assert.match(await page.textContent('#view-status'), /Access refused/);
    assert.equal(await page.evaluate(() => window.obscura.dataset), null, 'nothing opened');
    await page.close();
});
