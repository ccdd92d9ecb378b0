// The site works from any static host under a sub-path: a copy of dist/ served at /sub/path/.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import fsp from 'node:fs/promises';
import os from 'node:os';
import path from 'node:path';
import { serve, launch, open, labPages, canvasStats, hydrateDeferred, DIST } from './helpers.mjs';

test('dist/ works under /sub/path/', async () => {
  const root = await fsp.mkdtemp(path.join(os.tmpdir(), 'loopbook-subpath-'));
  const target = path.join(root, 'sub', 'path');
  await fsp.mkdir(target, { recursive: true });
  await fsp.cp(DIST, target, { recursive: true });
  const server = await serve(root);
  const browser = await launch();
  try {
    const base = server.url + 'sub/path/';
    const { page, problems } = await open(browser.context, base + 'index.html', base);
    for (const lab of labPages()) {
      await Promise.all([page.waitForNavigation(), page.click(`.lb-lab-list a[href="${lab}"]`)]);
      await page.waitForSelector('body[data-ready="true"]');
      // A page's second module (its deferred figures) loads from the sub-path too.
      await hydrateDeferred(page);
      assert.equal(new URL(page.url()).pathname, `/sub/path/${lab}`);
      if (await page.$('figure.lb-figure')) {
        await page.waitForFunction(() => [...document.querySelectorAll('.lb-chart')].every((c) => Number(c.dataset.draws || 0) > 0));
        const stats = await canvasStats(page, 'canvas.lb-plot');
        assert.ok(stats.length > 0 && stats.every((s) => s.inked > 2000), `${lab}: figures draw`);
      } else {
        // The bench page has no figures: its bench module and heartbeat worker load from here.
        await page.click('[data-bench-connect="virtual"]');
        await page.waitForSelector('.lb-bench-state[data-state="ready"]', { timeout: 20000 });
      }
      await Promise.all([page.waitForNavigation(), page.click('a.lb-home')]);
    }
    // Nothing was requested outside the sub-path.
    assert.deepEqual(problems, []);
    await page.close();
  } finally {
    await browser.close();
    await server.close();
    await fsp.rm(root, { recursive: true, force: true });
  }
});
