// The book on a phone and a tablet: every page at 360 × 740 and 768 × 1024, with touch and a
// device pixel ratio of 2. No page scrolls sideways, with every folded part open; every
// chart's label boxes stay on its canvas and overlap nothing; the chart's buttons and the
// sliders are targets of at least 44 px; the bench bar fits the screen.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { chromium } from 'playwright-core';
import { serve, CHROMIUM_ARGS, DIST, pages, hydrateDeferred, charts, checkLabels } from './helpers.mjs';

const DEVICES = [
  { name: 'phone', viewport: { width: 360, height: 740 } },
  { name: 'tablet', viewport: { width: 768, height: 1024 } },
];
// Figure kinds whose charts are curves in x order.
const CURVES = new Set(['step', 'sine', 'closed-loop', 'nonlinear', 'friction', 'estimator', 'identify']);

let server;
let browser;
before(async () => {
  server = await serve(DIST);
  browser = await chromium.launch({ executablePath: process.env.CHROMIUM || '/usr/bin/chromium', args: CHROMIUM_ARGS });
});
after(async () => {
  await browser?.close();
  await server?.close();
});

async function openTouch(device, file) {
  const context = await browser.newContext({
    viewport: device.viewport,
    deviceScaleFactor: 2,
    hasTouch: true,
    isMobile: true,
    serviceWorkers: 'block',
  });
  const page = await context.newPage();
  const problems = [];
  page.on('pageerror', (e) => problems.push(`pageerror: ${e.message}`));
  page.on('console', (m) => m.type() === 'error' && problems.push(`console.error: ${m.text()}`));
  await page.goto(server.url + file);
  const kind = await page.getAttribute('body', 'data-page');
  if (kind === 'lab' || kind === 'index') {
    await page.waitForSelector('body[data-ready="true"]', { timeout: 30000 });
    await hydrateDeferred(page);
  }
  return { context, page, problems };
}

for (const device of DEVICES) {
  for (const file of pages()) {
    test(`${file} on a ${device.name} (${device.viewport.width} × ${device.viewport.height}, touch)`, async (t) => {
      const { context, page, problems } = await openTouch(device, file);
      try {
        // Every folded part open (the parameter table, the device's description).
        await page.evaluate(() => document.querySelectorAll('details').forEach((d) => (d.open = true)));
        const { scroll, width } = await page.evaluate(() => ({
          scroll: document.documentElement.scrollWidth,
          width: document.documentElement.clientWidth,
        }));
        assert.ok(scroll <= width, `the page is ${scroll} px wide on a ${width} px screen`);

        for (const c of await charts(page)) checkLabels(`${c.id} on a ${device.name}`, c);

        const bar = await page.$('.lb-bench-bar');
        if (bar) {
          await bar.scrollIntoViewIfNeeded();
          for (const sel of ['.lb-bench-bar', '[data-bench-connect="virtual"]']) {
            const box = await page.locator(sel).first().boundingBox();
            assert.ok(box && box.x >= 0 && box.x + box.width <= width + 0.5, `${sel} leaves the screen: ${JSON.stringify(box)}`);
          }
        }

        const figure = await page.evaluateHandle((kinds) =>
          [...document.querySelectorAll('figure.lb-figure')].find((f) => kinds.includes(f.dataset.kind) && f.querySelector('.lb-chart-stack:not([hidden])')),
          [...CURVES],
        );
        if (!(await figure.evaluate((f) => Boolean(f)))) return;
        const chart = await figure.$('.lb-chart');
        await chart.scrollIntoViewIfNeeded();
        // Targets a finger can hit.
        for (const b of await chart.$$('.lb-chart-tools .lb-btn:not([hidden])')) {
          const box = await b.boundingBox();
          assert.ok(box.height >= 44 && box.width >= 44, `a ${box.width} × ${box.height} px button`);
        }
        const range = await figure.$('input.lb-slider-range');
        if (range) assert.ok((await range.boundingBox()).height >= 44, 'the slider is too thin for a finger');
        t.diagnostic(`targets checked on ${await figure.evaluate((f) => f.id)}`);
        assert.deepEqual(problems, []);
      } finally {
        await context.close();
      }
    });
  }
}
