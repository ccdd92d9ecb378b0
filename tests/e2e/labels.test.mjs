// Charts a student can read, with the browser's own fonts: on every chart of every lab page, at
// a narrow and a wide window, the label boxes the drawing placed (the chart's `data-labels`, in
// CSS px) overlap no other label box, stay on the canvas, and hide at most 3 % of any trace's
// samples (the share each box reports; the native test `tests/tests/chart_labels.rs` checks
// that share against the chart's data). Then again with every slider at its far end.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { open, useSite, figurePages, charts, checkLabels as check } from './helpers.mjs';

const site = useSite();
const WIDTHS = [800, 1280];

/// Sets the viewport and waits until every chart has drawn at the new size.
async function resize(page, width) {
  const before = await page.$$eval('.lb-chart', (cs) => cs.map((c) => Number(c.dataset.draws || 0)));
  await page.setViewportSize({ width, height: 900 });
  await page.waitForFunction(
    (before) => [...document.querySelectorAll('.lb-chart')].every((c, i) => Number(c.dataset.draws || 0) > before[i]),
    before,
    { timeout: 15000 },
  );
}

/// Moves every slider to the end of its travel and waits for its figure to redraw.
async function slidersToEnd(page) {
  const before = await page.$$eval('figure.lb-figure', (figs) =>
    figs.map((f) => {
      const draws = [...f.querySelectorAll('.lb-chart')].map((c) => Number(c.dataset.draws || 0));
      const ranges = [...f.querySelectorAll('input.lb-slider-range')];
      for (const r of ranges) {
        r.value = r.max;
        r.dispatchEvent(new Event('input', { bubbles: true }));
      }
      return ranges.length > 0 ? draws : [];
    }),
  );
  await page.waitForFunction(
    (before) =>
      [...document.querySelectorAll('figure.lb-figure')].every((f, i) =>
        [...f.querySelectorAll('.lb-chart')].every((c, k) => !(k in before[i]) || Number(c.dataset.draws || 0) > before[i][k]),
      ),
    before,
    { timeout: 15000 },
  );
}

for (const file of figurePages()) {
  test(`${file}: chart labels overlap nothing and hide no data`, async () => {
    const { page, problems } = await open(site.browser.context, site.server.url + file, site.server.url);
    let boxes = 0;
    for (const width of WIDTHS) {
      await resize(page, width);
      for (const c of await charts(page)) {
        check(`${c.id} at ${width} px`, c);
        boxes += c.labels.length;
      }
    }
    await slidersToEnd(page);
    for (const c of await charts(page)) {
      check(`${c.id} at ${WIDTHS.at(-1)} px, sliders at their ends`, c);
      boxes += c.labels.length;
    }
    assert.ok(boxes > 0, 'no label boxes at all');
    assert.deepEqual(problems, []);
    await page.close();
  });
}
