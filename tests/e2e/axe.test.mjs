// Accessibility: axe-core (tests/e2e/node_modules/axe-core, evaluated in the page, which the
// pages' Content-Security-Policy does not apply to) finds no violation on any page of the
// built site, once its figures have drawn.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import { createRequire } from 'node:module';
import { open, pages, useSite } from './helpers.mjs';

const site = useSite();
const AXE = fs.readFileSync(createRequire(import.meta.url).resolve('axe-core/axe.min.js'), 'utf8');

for (const file of pages()) {
  test(`${file}: axe finds no accessibility violation`, async () => {
    const { page, problems } = await open(site.browser.context, site.server.url + file, site.server.url);
    // Every chart with data has drawn (and so has its text alternative).
    const drawn = () => [...document.querySelectorAll('.lb-chart')].every((c) => c.querySelector('.lb-chart-stack').hidden || Number(c.dataset.draws || 0) > 0);
    await page.waitForFunction(drawn, null, { timeout: 15000 });
    await page.evaluate(AXE);
    const violations = await page.evaluate(async () => {
      const r = await window.axe.run(document, { resultTypes: ['violations'] });
      return r.violations.map((v) => ({ id: v.id, impact: v.impact, help: v.help, nodes: v.nodes.map((n) => n.target.join(' ')).slice(0, 5) }));
    });
    assert.deepEqual(violations, [], JSON.stringify(violations, null, 2));
    assert.deepEqual(problems, []);
    await page.close();
  });
}
