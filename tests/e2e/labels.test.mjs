// Charts a student can read, with the browser's own fonts: on every chart of every lab page, at
// a narrow and a wide window, the label boxes the drawing placed (the chart's `data-labels`, in
// CSS px) overlap no other label box, stay on the canvas, and hide at most 3 % of any trace's
// samples (the share each box reports; the native test `tests/tests/chart_labels.rs` checks
// that share against the chart's data). Then again with every slider at its far end.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { open, useSite, figurePages } from './helpers.mjs';

const site = useSite();
const WIDTHS = [800, 1280];
const MAX_COVER = 0.03;

/// Every chart's label boxes and canvas size.
async function charts(page) {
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

function check(what, chart) {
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
