// Moving a slider re-draws the plot (checked by pixel difference); the data tip, pinned
// points, box zoom and reset work on a chart.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { open, labPages, snapshot, pixelsChanged, draws, waitForDraw, useSite, figurePages } from './helpers.mjs';

const site = useSite();

/// Moves a range input to `fraction` of its travel and fires `input`, as a drag does.
async function moveSlider(range, fraction) {
  await range.evaluate((r, f) => {
    const min = Number(r.min);
    const max = Number(r.max);
    const step = Number(r.step) || 1;
    const v = min + Math.round(((max - min) * f) / step) * step;
    r.value = String(v);
    r.dispatchEvent(new Event('input', { bubbles: true }));
    r.dispatchEvent(new Event('change', { bubbles: true }));
  }, fraction);
}

for (const file of figurePages()) {
  test(`${file}: moving each slider changes its plot`, async () => {
    const { page, problems } = await open(site.browser.context, site.server.url + file, site.server.url);
    const figures = await page.$$('figure.lb-figure');
    let checked = 0;
    for (const fig of figures) {
      const id = await fig.getAttribute('id');
      const sliders = await fig.$$('input.lb-slider-range');
      if (sliders.length === 0) continue;
      const chart = await fig.$('.lb-chart');
      const canvas = await fig.$('canvas.lb-plot');
      for (const [i, range] of sliders.entries()) {
        const start = Number(await range.inputValue());
        const min = Number(await range.getAttribute('min'));
        const max = Number(await range.getAttribute('max'));
        const fraction = (start - min) / (max - min) > 0.5 ? 0.2 : 0.8;
        await snapshot(page, canvas, `${id}-${i}`);
        const notes = await fig.$eval('.lb-notes', (e) => e.textContent);
        const n = await draws(chart);
        await moveSlider(range, fraction);
        await waitForDraw(page, chart, n);
        const changed = await pixelsChanged(page, canvas, `${id}-${i}`);
        // A pole–zero map whose numbers stay put is allowed to look the same (the poles of
        // b/s² sit at the origin for every b, which is the point of that figure).
        const same = (await fig.getAttribute('data-kind')) === 'pzmap' && notes === (await fig.$eval('.lb-notes', (e) => e.textContent));
        assert.ok(changed > 200 || same, `${id}: slider ${i} changed only ${changed} pixels`);
        assert.equal(await fig.getAttribute('data-error'), null, `${id}: slider ${i} made the figure fail`);
        checked++;
      }
    }
    if (!file.startsWith('workbench')) assert.ok(checked > 0, 'the page has sliders');
    assert.deepEqual(problems, []);
    await page.close();
  });
}

test('data tip, pins, Δ, box zoom and reset', async () => {
  const file = labPages().find((f) => f.startsWith('hexamotor')) || labPages()[0];
  const { page, problems } = await open(site.browser.context, site.server.url + file, site.server.url);
  const chart = await page.$('.lb-chart');
  const overlay = await chart.$('canvas.lb-overlay');
  const plot = await chart.$('canvas.lb-plot');
  await chart.scrollIntoViewIfNeeded();
  const box = await overlay.boundingBox();
  // Hover over the middle of the plot: a tip appears on the overlay.
  await page.mouse.move(box.x + box.width * 0.3, box.y + box.height * 0.5);
  const inked = () =>
    overlay.evaluate((c) => {
      const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
      let n = 0;
      for (let i = 3; i < d.length; i += 4) if (d[i] > 0) n++;
      return n;
    });
  await page.waitForFunction((c) => {
    const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    for (let i = 3; i < d.length; i += 4) if (d[i] > 0) return true;
    return false;
  }, overlay);
  const hover = await inked();
  assert.ok(hover > 300, `hover tip: ${hover} pixels`);
  // Click pins it; shift-click a second point shows the Δ box.
  await page.mouse.click(box.x + box.width * 0.3, box.y + box.height * 0.5);
  await page.keyboard.down('Shift');
  await page.mouse.click(box.x + box.width * 0.6, box.y + box.height * 0.4);
  await page.keyboard.up('Shift');
  await page.mouse.move(box.x + 2, box.y + 2);
  assert.ok((await inked()) > 300, 'pinned points and the Δ label stay on the overlay');
  // Drag a box: the plot zooms (redraws with other pixels).
  await snapshot(page, plot, 'zoom');
  const n = await draws(chart);
  await page.mouse.move(box.x + box.width * 0.2, box.y + box.height * 0.2);
  await page.mouse.down();
  await page.mouse.move(box.x + box.width * 0.5, box.y + box.height * 0.6, { steps: 5 });
  await page.mouse.up();
  await waitForDraw(page, chart, n);
  assert.ok((await pixelsChanged(page, plot, 'zoom')) > 1000, 'box zoom redraws the plot');
  // Reset returns to the full view.
  const m = await draws(chart);
  await (await chart.$('.lb-btn-reset')).click();
  await waitForDraw(page, chart, m);
  assert.ok((await pixelsChanged(page, plot, 'zoom')) < 50, 'reset returns to the first view');
  assert.deepEqual(problems, []);
  await page.close();
});

test('charts redraw at the new size when the window changes', async () => {
  const file = labPages().find((f) => f.startsWith('hexamotor')) || labPages()[0];
  const { page, problems } = await open(site.browser.context, site.server.url + file, site.server.url);
  const chart = await page.$('.lb-chart');
  const width = () => chart.$eval('canvas.lb-plot', (c) => c.width);
  const before = await width();
  const n = await draws(chart);
  await page.setViewportSize({ width: 700, height: 900 });
  await waitForDraw(page, chart, n);
  const after = await width();
  assert.ok(after < before - 100, `canvas ${before} → ${after} px wide`);
  await page.setViewportSize({ width: 1200, height: 900 });
  assert.deepEqual(problems, []);
  await page.close();
});

test('log axes: offered where the data allow them, and they redraw the plot', async () => {
  const file = labPages().find((f) => f.startsWith('hexamotor')) || labPages()[0];
  const { page, problems } = await open(site.browser.context, site.server.url + file, site.server.url);
  const kinds = await page.$$eval('figure.lb-figure', (fs) => fs.map((f) => [f.id, f.dataset.kind]));
  const byKind = (k) => kinds.find(([, kind]) => kind === k)?.[0];
  // A step response from rest has no negative values: log y is offered; its time axis starts
  // at zero with positive values after it, so log x is offered too.
  const step = await page.$(`#${byKind('step')} .lb-chart`);
  await step.scrollIntoViewIfNeeded();
  const logY = await step.$('.lb-btn-logy');
  assert.equal(await logY.isVisible(), true, 'log y is offered on a step response');
  assert.equal(await logY.getAttribute('aria-pressed'), 'false');
  const plot = await step.$('canvas.lb-plot');
  await snapshot(page, plot, 'logy');
  let n = await draws(step);
  await logY.click();
  await waitForDraw(page, step, n);
  assert.equal(await logY.getAttribute('aria-pressed'), 'true');
  assert.ok((await pixelsChanged(page, plot, 'logy')) > 1000, 'log y redraws the plot');
  n = await draws(step);
  await logY.click();
  await waitForDraw(page, step, n);
  assert.equal(await logY.getAttribute('aria-pressed'), 'false');
  assert.ok((await pixelsChanged(page, plot, 'logy')) < 50, 'and back to the first view');
  // A sine wave goes negative: no log y there. A Bode plot starts with log ω, which can be
  // switched to a linear axis.
  const sine = await page.$(`#${byKind('sine')} .lb-chart`);
  assert.equal(await (await sine.$('.lb-btn-logy')).isVisible(), false, 'no log y for a sine');
  const bode = await page.$(`#${byKind('bode')} .lb-chart`);
  const logX = await bode.$('.lb-btn-logx');
  assert.equal(await logX.isVisible(), true);
  assert.equal(await logX.getAttribute('aria-pressed'), 'true', 'Bode plots start on log ω');
  n = await draws(bode);
  await logX.click();
  await waitForDraw(page, bode, n);
  assert.equal(await logX.getAttribute('aria-pressed'), 'false');
  assert.deepEqual(problems, []);
  await page.close();
});
