// Shared helpers of the end-to-end suite: a static server, the browser, and page checks.
import http from 'node:http';
import fs from 'node:fs';
import fsp from 'node:fs/promises';
import os from 'node:os';
import path from 'node:path';
import assert from 'node:assert/strict';
import { before, after } from 'node:test';
import { chromium } from 'playwright-core';

export const DIST = path.resolve(process.env.LOOPBOOK_DIST || path.join(import.meta.dirname, '..', '..', 'dist'));

const MIME = {
  '.html': 'text/html; charset=utf-8',
  '.css': 'text/css; charset=utf-8',
  '.js': 'text/javascript; charset=utf-8',
  '.wasm': 'application/wasm',
  '.json': 'application/json',
  '.svg': 'image/svg+xml',
  '.png': 'image/png',
};

/// Serves `root` on 127.0.0.1 at a free port. Only GET; no directory listing; no escapes.
export async function serve(root) {
  const server = http.createServer(async (req, res) => {
    try {
      const url = new URL(req.url, 'http://x');
      let file = path.join(root, decodeURIComponent(url.pathname));
      if (!file.startsWith(root)) throw new Error('escape');
      let st = await fsp.stat(file).catch(() => null);
      if (st && st.isDirectory()) {
        file = path.join(file, 'index.html');
        st = await fsp.stat(file).catch(() => null);
      }
      if (!st) {
        res.writeHead(404, { 'content-type': 'text/plain' });
        res.end('not found');
        return;
      }
      res.writeHead(200, { 'content-type': MIME[path.extname(file)] || 'application/octet-stream' });
      fs.createReadStream(file).pipe(res);
    } catch {
      res.writeHead(400);
      res.end();
    }
  });
  await new Promise((resolve) => server.listen(0, '127.0.0.1', resolve));
  const { port } = server.address();
  return { url: `http://127.0.0.1:${port}/`, close: () => new Promise((r) => server.close(r)) };
}

export const CHROMIUM_ARGS = [
  '--headless',
  '--no-sandbox',
  '--disable-gpu',
  '--disable-quic',
  '--no-first-run',
  '--disable-background-networking',
  '--disable-component-update',
  '--disable-sync',
];

/// Starts Debian's Chromium with a fresh profile. The site's service worker is blocked unless
/// `serviceWorkers: 'allow'` (the offline test): the other tests see the network as it is.
export async function launch({ serviceWorkers = 'block' } = {}) {
  const userDataDir = await fsp.mkdtemp(path.join(os.tmpdir(), 'loopbook-chromium-'));
  const context = await chromium.launchPersistentContext(userDataDir, {
    executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
    headless: true,
    args: CHROMIUM_ARGS,
    acceptDownloads: true,
    viewport: { width: 1200, height: 900 },
    serviceWorkers,
  });
  return {
    context,
    async close() {
      await context.close();
      await fsp.rm(userDataDir, { recursive: true, force: true });
    },
  };
}

/// Opens `url` in a new tab and records every console error, page error and failed or
/// third-party request.
export async function open(context, url, base) {
  const page = await context.newPage();
  const problems = [];
  // A Content-Security-Policy violation is reported as a console error too.
  await page.addInitScript(() => {
    document.addEventListener('securitypolicyviolation', (e) => {
      console.error(`CSP violation: ${e.violatedDirective} blocked ${e.blockedURI || 'inline code'}`);
    });
  });
  page.on('console', (msg) => {
    if (msg.type() === 'error') problems.push(`console.error: ${msg.text()}`);
  });
  page.on('pageerror', (err) => problems.push(`pageerror: ${err.message}`));
  page.on('requestfailed', (req) => {
    // Chromium cancels a page's favicon fetch when the page is left before it lands; that is
    // the browser's choice, not a missing file (a missing file is an HTTP 404, caught below).
    const cancelled = (req.failure()?.errorText || '').includes('ERR_ABORTED');
    if (cancelled && req.url().endsWith('/favicon.svg')) return;
    problems.push(`request failed: ${req.url()} (${req.failure()?.errorText || 'no reason given'})`);
  });
  page.on('request', (req) => {
    const u = req.url();
    if (!u.startsWith(base) && !u.startsWith('data:') && !u.startsWith('blob:')) {
      problems.push(`third-party request: ${u}`);
    }
  });
  page.on('response', (res) => {
    if (res.status() >= 400) problems.push(`HTTP ${res.status()}: ${res.url()}`);
  });
  await page.goto(url);
  // Pages built from the site's shell say when they are ready; any other page is waited for
  // until it has loaded and drawn two frames.
  const kind = await page.getAttribute('body', 'data-page');
  if (['lab', 'index', '404'].includes(kind)) {
    await page.waitForSelector('body[data-ready="true"]', { timeout: 30000 });
    await hydrateDeferred(page);
  } else {
    await page.waitForLoadState('load');
    await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
  }
  return { page, problems };
}

/// On a page whose figures of some kinds come from a second module (`data-deferred-module`),
/// scrolls to the first of them, waits until that module has brought them to life, and scrolls
/// back to the top: the tests then see every figure as a student who scrolled does.
export async function hydrateDeferred(page) {
  if (!(await page.getAttribute('body', 'data-deferred-module'))) return;
  const waiting = await page.$('figure.lb-figure[data-deferred="waiting"]');
  if (!waiting) return;
  await waiting.scrollIntoViewIfNeeded();
  await page.waitForSelector('body[data-deferred-ready="true"]', { timeout: 30000 });
  await page.evaluate(() => window.scrollTo(0, 0));
}

/// The share of a trace's samples a label box may hide.
const MAX_COVER = 0.03;

/// Every chart's label boxes (its `data-labels`, CSS px) and canvas size.
export async function charts(page) {
  return page.$$eval('.lb-chart', (cs) =>
    cs
      .filter((c) => !c.querySelector('.lb-chart-stack').hidden)
      .map((c) => {
        const canvas = c.querySelector('canvas.lb-plot');
        return {
          id: c.closest('figure')?.id || '?',
          width: canvas.clientWidth,
          height: canvas.clientHeight,
          labels: JSON.parse(c.dataset.labels || 'null'),
        };
      }),
  );
}

/// Every label box is on the canvas, hides at most 3 % of a trace and overlaps no other.
export function checkLabels(what, chart) {
  assert.ok(Array.isArray(chart.labels), `${what}: no data-labels`);
  const eps = 0.01;
  for (const [k, a] of chart.labels.entries()) {
    const name = `${what}: ${a.item} ${a.i} at (${a.x}, ${a.y}) ${a.w}×${a.h}`;
    assert.ok(a.w > 0 && a.h > 0, `${name}: empty`);
    assert.ok(a.x >= -eps && a.y >= -eps && a.x + a.w <= chart.width + eps && a.y + a.h <= chart.height + eps, `${name} leaves the ${chart.width}×${chart.height} canvas`);
    assert.ok(a.cover <= MAX_COVER, `${name} covers ${(100 * a.cover).toFixed(1)} % of a trace`);
    for (const b of chart.labels.slice(k + 1)) {
      const overlap = a.x < b.x + b.w - eps && b.x < a.x + a.w - eps && a.y < b.y + b.h - eps && b.y < a.y + a.h - eps;
      assert.ok(!overlap, `${name} overlaps ${b.item} ${b.i} at (${b.x}, ${b.y}) ${b.w}×${b.h}`);
    }
  }
}

/// The HTML pages of the built site.
export function pages() {
  return fs.readdirSync(DIST).filter((f) => f.endsWith('.html')).sort();
}

/// The lab pages (those with an `<article class="lb-lab">`).
export function labPages() {
  return pages().filter((f) => fs.readFileSync(path.join(DIST, f), 'utf8').includes('<article class="lb-lab"'));
}

/// The lab pages with figures (all but the bench page, whose lab has experiments only).
export function figurePages() {
  return labPages().filter((f) => fs.readFileSync(path.join(DIST, f), 'utf8').includes('class="lb-figure"'));
}

/// Pixel statistics of every canvas matching `selector` inside `root`.
export async function canvasStats(page, selector) {
  return page.$$eval(selector, (cs) =>
    cs.map((c) => {
      if (!c.width || !c.height) return { width: 0, height: 0, inked: 0 };
      const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
      let inked = 0;
      let coloured = 0;
      for (let i = 0; i < d.length; i += 4) {
        if (d[i + 3] > 0 && (d[i] < 235 || d[i + 1] < 235 || d[i + 2] < 235)) inked++;
        if (d[i + 3] > 0 && Math.max(d[i], d[i + 1], d[i + 2]) - Math.min(d[i], d[i + 1], d[i + 2]) > 60) coloured++;
      }
      return { width: c.width, height: c.height, inked, coloured };
    }),
  );
}

/// Keeps a copy of a canvas's pixels under `key` (in the page), for `pixelsChanged`.
export async function snapshot(page, canvas, key) {
  await canvas.evaluate((c, key) => {
    window.__lbSnap = window.__lbSnap || {};
    window.__lbSnap[key] = c.getContext('2d').getImageData(0, 0, c.width, c.height).data.slice();
  }, key);
}

/// How many pixels of the canvas differ from its snapshot `key`.
export async function pixelsChanged(page, canvas, key) {
  return canvas.evaluate((c, key) => {
    const a = window.__lbSnap[key];
    const b = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    if (a.length !== b.length) return Infinity;
    let n = 0;
    for (let i = 0; i < a.length; i += 4) {
      if (a[i] !== b[i] || a[i + 1] !== b[i + 1] || a[i + 2] !== b[i + 2]) n++;
    }
    return n;
  }, key);
}

/// The number of draws a chart has done.
export async function draws(chart) {
  return Number((await chart.getAttribute('data-draws')) || 0);
}

/// Waits until the chart has drawn more than `before` times.
export async function waitForDraw(page, chart, before) {
  await page.waitForFunction(([c, n]) => Number(c.getAttribute('data-draws') || 0) > n, [chart, before], { timeout: 15000 });
}

/// Evaluates an expression of the Loopbook language in the page, with `vars`.
export async function evaluate(page, src, vars) {
  return page.evaluate(
    async ([src, vars]) => {
      // The module the page itself loaded (main.js), already initialised.
      const m = await import(`./pkg/${document.body.dataset.module}.js`);
      return m.evaluate(src, JSON.stringify(vars));
    },
    [src, vars],
  );
}

/// The parameter values the page is using (defaults or the student's variant).
export async function values(page) {
  return JSON.parse(await page.getAttribute('article.lb-lab', 'data-values'));
}

/// Waits for a download triggered by `action` and returns its name and bytes.
export async function download(page, action) {
  const [d] = await Promise.all([page.waitForEvent('download', { timeout: 15000 }), action()]);
  const file = await d.path();
  return { name: d.suggestedFilename(), bytes: await fsp.readFile(file) };
}

/// The site and a browser for the tests of one file: served from `root` before the first test
/// and closed after the last. Read `site.server` and `site.browser` inside the tests.
export function useSite(root = DIST) {
  const site = { server: null, browser: null };
  before(async () => {
    site.server = await serve(root);
    site.browser = await launch();
  });
  after(async () => {
    await site.browser?.close();
    await site.server?.close();
  });
  return site;
}
