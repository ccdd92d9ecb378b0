// Every page of the built site loads with no console error, page error, failed or third-party
// request, and every figure on it draws something.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { open, pages, labPages, canvasStats, useSite } from './helpers.mjs';

const site = useSite();

for (const file of pages().filter((f) => f !== '404.html')) {
  test(`${file} loads cleanly`, async () => {
    const { page, problems } = await open(site.browser.context, site.server.url + file, site.server.url);
    if (await page.$('.lb-footer')) assert.match(await page.textContent('.lb-footer'), /v\d+\.\d+/);
    // Let pending frames run so late errors are caught too.
    await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
    assert.deepEqual(problems, []);
    await page.close();
  });
}

for (const file of labPages()) {
  test(`${file} downloads the one lab module it names`, async () => {
    const page = await site.browser.context.newPage();
    const modules = [];
    page.on('request', (req) => {
      const m = /pkg\/(loopbook_[a-z_]+)_bg\.wasm$/.exec(req.url());
      if (m) modules.push(m[1]);
    });
    await page.goto(site.server.url + file);
    await page.waitForSelector('body[data-ready="true"]', { timeout: 30000 });
    const named = await page.getAttribute('body', 'data-module');
    await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
    assert.deepEqual(modules, [named]);
    // The kinds the page's module lacks come from its second module, once one of their figures
    // nears the viewport, and not before.
    const deferred = await page.getAttribute('body', 'data-deferred-module');
    if (deferred) {
      const waiting = await page.$$('figure.lb-figure[data-deferred="waiting"]');
      assert.ok(waiting.length > 0, 'a page with a deferred module has figures waiting for it');
      assert.match(await waiting[0].textContent(), /loads as you scroll to it/);
      await waiting[0].scrollIntoViewIfNeeded();
      await page.waitForSelector('body[data-deferred-ready="true"]', { timeout: 30000 });
      assert.deepEqual(modules, [named, deferred]);
      assert.equal(await page.$('figure.lb-figure[data-deferred]'), null, 'every waiting figure is set up');
      assert.equal(await page.$('.lb-figure-loading'), null);
    }
    // The HexaMotor chapter needs no pole-zero plot, root locus, animation or workbench.
    if (file === 'hexamotor-velocity.html') assert.doesNotMatch(named, /pzmap|rlocus|ball_beam|workbench/);
    await page.close();
  });
}

test('the index lists every lab', async () => {
  const { page, problems } = await open(site.browser.context, site.server.url + 'index.html', site.server.url);
  const links = await page.$$eval('.lb-lab-list a', (as) => as.map((a) => a.getAttribute('href')));
  for (const lab of labPages()) assert.ok(links.includes(lab), `${lab} is not listed`);
  assert.ok(links.every((h) => !h.startsWith('/') && !h.includes('//')), 'links must be relative');
  assert.deepEqual(problems, []);
  await page.close();
});

for (const file of labPages()) {
  test(`${file}: every figure draws`, async () => {
    const { page, problems } = await open(site.browser.context, site.server.url + file, site.server.url);
    const figures = await page.$$('figure.lb-figure');
    // The bench page is a lab of experiments only.
    const experiments = await page.$$('section.lb-experiment');
    assert.ok(figures.length > 0 || (file === 'bench.html' && experiments.length > 0), 'a lab page has figures');
    for (const fig of figures) {
      const id = await fig.getAttribute('id');
      await fig.scrollIntoViewIfNeeded();
      assert.equal(await fig.getAttribute('data-error'), null, `${id} shows an error: ${await fig.$eval('.lb-figure-error', (e) => e.textContent).catch(() => '')}`);
      await page.waitForFunction((f) => [...f.querySelectorAll('.lb-chart')].every((c) => Number(c.dataset.draws || 0) > 0), fig, { timeout: 15000 });
      const stats = await canvasStats(page, `#${id} canvas.lb-plot, #${id} canvas.lb-beam-canvas`);
      assert.ok(stats.length > 0, `${id} has a canvas`);
      for (const s of stats) {
        assert.ok(s.width > 100 && s.height > 50, `${id}: canvas ${s.width}×${s.height}`);
        assert.ok(s.inked > 2000, `${id}: only ${s.inked} inked pixels`);
        assert.ok(s.coloured > 50, `${id}: no data colour on the plot`);
      }
    }
    assert.deepEqual(problems, []);
    await page.close();
  });
}

test('an unknown page gets the 404 page', async () => {
  const page = await site.browser.context.newPage();
  const res = await page.goto(site.server.url + 'no-such-page.html');
  assert.equal(res.status(), 404);
  await page.close();
});
