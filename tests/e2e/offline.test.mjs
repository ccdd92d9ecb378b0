// The book offline: one visit caches the whole built site (sw.js, written by `cargo xtask
// build`), after which, with the network gone, every page loads, a slider redraws its plot, an
// answer is checked and the virtual bench runs a step. A new build deployed while a lab is open
// is offered, not forced: the open page keeps its version until the student reloads, and the
// saved answers survive the update. Chromium also finds the site installable.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import fsp from 'node:fs/promises';
import os from 'node:os';
import path from 'node:path';
import { serve, launch, pages, labPages, draws, waitForDraw, DIST } from './helpers.mjs';

/// The worker's version and precache list, from the built sw.js.
function worker(root) {
  const sw = fs.readFileSync(path.join(root, 'sw.js'), 'utf8');
  const version = /const VERSION = '([0-9a-f]+)'/.exec(sw)?.[1];
  const files = JSON.parse(/const FILES = (\[[^\]]*\])/.exec(sw)?.[1] || '[]');
  return { sw, version, files };
}

async function cachedFiles(page) {
  return page.evaluate(async () => {
    const keys = await caches.keys();
    const mine = keys.filter((k) => k.startsWith('loopbook-'));
    const out = {};
    for (const k of mine) out[k] = (await (await caches.open(k)).keys()).length;
    return out;
  });
}

test('after one visit every page works offline, and a new version waits for a reload', async (t) => {
  const root = await fsp.mkdtemp(path.join(os.tmpdir(), 'loopbook-offline-'));
  await fsp.cp(DIST, root, { recursive: true });
  const server = await serve(root);
  const browser = await launch({ serviceWorkers: 'allow' });
  const { context } = browser;
  try {
    const { version, files } = worker(root);
    assert.match(version, /^[0-9a-f]{16}$/);
    // Every file of the build is precached, the pages and modules among them.
    const all = [];
    const walk = (dir, prefix) => {
      for (const e of fs.readdirSync(dir, { withFileTypes: true })) {
        if (e.isDirectory()) walk(path.join(dir, e.name), `${prefix}${e.name}/`);
        else all.push(`${prefix}${e.name}`);
      }
    };
    walk(root, '');
    // (The gzip copies beside the files are the same files to a server, not more of them.)
    const served = all.filter((f) => f !== 'sw.js' && f !== '.loopbook-dist' && !f.endsWith('.gz'));
    assert.deepEqual([...files].sort(), served.sort());

    // The first visit: the worker installs, caches everything and takes control.
    const page = await context.newPage();
    const problems = [];
    page.on('pageerror', (err) => problems.push(`pageerror: ${err.message}`));
    page.on('console', (msg) => {
      if (msg.type() === 'error') problems.push(`console.error: ${msg.text()}`);
    });
    await page.goto(server.url + 'index.html');
    await page.waitForSelector('body[data-offline="registered"]', { timeout: 30000 });
    await page.evaluate(() => navigator.serviceWorker.ready);
    await page.waitForFunction(() => navigator.serviceWorker.controller !== null, null, { timeout: 30000 });
    assert.deepEqual(await cachedFiles(page), { [`loopbook-${version}`]: files.length });
    // Chromium would offer to install the book.
    const cdp = await context.newCDPSession(page);
    const { installabilityErrors } = await cdp.send('Page.getInstallabilityErrors');
    assert.deepEqual(installabilityErrors, [], JSON.stringify(installabilityErrors));

    // Offline: every page, a slider, an answer, the virtual bench.
    await context.setOffline(true);
    for (const file of pages()) {
      await page.goto(server.url + file);
      if (file === '404.html') continue;
      await page.waitForSelector('body[data-ready="true"]', { timeout: 30000 });
      assert.equal(await page.$('.lb-banner-error'), null, `${file}: ${await page.textContent('body')}`.slice(0, 300));
    }
    // The folder itself is its contents page.
    await page.goto(server.url);
    await page.waitForSelector('.lb-lab-list');
    const lab = labPages().find((f) => f.startsWith('hexamotor'));
    await page.goto(server.url + lab);
    await page.waitForSelector('body[data-ready="true"]');
    const fig = await page.$('figure.lb-figure:has(input.lb-slider-range)');
    const chart = await fig.$('.lb-chart');
    const before = await draws(chart);
    await (await fig.$('input.lb-slider-range')).evaluate((r) => {
      r.value = String((Number(r.min) + Number(r.max)) / 2);
      r.dispatchEvent(new Event('input', { bubbles: true }));
    });
    await waitForDraw(page, chart, before);
    const ex = await page.$('section.lb-exercise:has(input.lb-answer-input)');
    await (await ex.$('input.lb-answer-input')).fill('1');
    await (await ex.$('button.lb-check')).click();
    await page.waitForFunction((e) => e.hasAttribute('data-result'), ex);
    t.diagnostic(`offline answer: ${await ex.getAttribute('data-result')}`);
    // A page the deferred module serves, and the bench with its own module.
    await page.goto(server.url + 'nonlinear.html');
    await page.waitForSelector('body[data-ready="true"]');
    await (await page.$('figure.lb-figure[data-deferred="waiting"]')).scrollIntoViewIfNeeded();
    await page.waitForSelector('body[data-deferred-ready="true"]', { timeout: 30000 });
    await page.goto(server.url + 'bench.html');
    await page.waitForSelector('body[data-ready="true"]');
    await page.click('[data-bench-connect="virtual"]');
    await page.waitForSelector('.lb-bench-state[data-state="ready"]', { timeout: 20000 });
    await page.click('.lb-bench-arm');
    await page.waitForSelector('.lb-bench-armed[data-armed="true"]');
    await page.click('#exp-step-0-7 .lb-experiment-run');
    await page.waitForSelector('#exp-step-0-7 .lb-experiment-status[data-state="done"]', { timeout: 30000 });
    await page.click('.lb-bench-disarm');
    await context.setOffline(false);

    // A new build is deployed while a lab page is open: a changed page and a new worker.
    await page.goto(server.url + lab);
    await page.waitForSelector('body[data-ready="true"]');
    const answered = await page.evaluate(() => Object.keys(localStorage).length);
    const marker = 'This line is new in the second build.';
    const labFile = path.join(root, lab);
    fs.writeFileSync(labFile, fs.readFileSync(labFile, 'utf8').replace('</main>', `<p class="lb-new-build">${marker}</p></main>`));
    const next = '0123456789abcdef';
    fs.writeFileSync(path.join(root, 'sw.js'), worker(root).sw.replace(`const VERSION = '${version}'`, `const VERSION = '${next}'`));
    // The browser looks for a new worker on navigation; the open page is told, and keeps its
    // version meanwhile.
    await page.evaluate(() => navigator.serviceWorker.getRegistration().then((r) => r.update()));
    await page.waitForSelector('.lb-update', { timeout: 30000 });
    assert.match(await page.textContent('.lb-update'), /new version/);
    assert.equal(await page.$('.lb-new-build'), null, 'the open page is not changed under the student');
    const other = await context.newPage();
    await other.goto(server.url + lab);
    await other.waitForSelector('body[data-ready="true"]');
    assert.equal(await other.$('.lb-new-build'), null, 'until the reload, every tab has the old version');
    await other.close();
    // Reload on the student's word: the new version, the answers still there.
    await Promise.all([page.waitForNavigation({ timeout: 30000 }), page.click('.lb-update-reload')]);
    await page.waitForSelector('body[data-ready="true"]');
    assert.equal(await page.textContent('.lb-new-build'), marker);
    assert.deepEqual(await cachedFiles(page), { [`loopbook-${next}`]: files.length }, 'the old cache is gone');
    assert.equal(await page.evaluate(() => Object.keys(localStorage).length), answered);
    assert.deepEqual(problems, []);
    await page.close();
  } finally {
    await browser.close();
    await server.close();
    await fsp.rm(root, { recursive: true, force: true });
  }
});
