// Exports download and parse: a figure as PNG, SVG and CSV; the answers as JSON, with the
// print-friendly report shown in the page.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { open, labPages, download, evaluate, values, useSite } from './helpers.mjs';

const site = useSite();

const lab = () => labPages().find((f) => f.startsWith('hexamotor')) || labPages()[0];

test('a figure exports PNG, SVG and CSV', async () => {
  const { page, problems } = await open(site.browser.context, site.server.url + lab(), site.server.url);
  const fig = await page.$('figure.lb-figure');
  const id = (await fig.getAttribute('id')).replace(/^fig-/, '');
  const title = JSON.parse(await fig.getAttribute('data-spec')).title;
  await fig.scrollIntoViewIfNeeded();

  const png = await download(page, () => fig.$eval('.lb-btn-png', (b) => b.click()));
  assert.equal(png.name, `${id}-1.png`);
  assert.deepEqual([...png.bytes.subarray(0, 8)], [0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a]);
  const width = png.bytes.readUInt32BE(16);
  const height = png.bytes.readUInt32BE(20);
  assert.ok(width > 200 && height > 100, `PNG ${width}×${height}`);

  const svg = await download(page, () => fig.$eval('.lb-btn-svg', (b) => b.click()));
  assert.equal(svg.name, `${id}-1.svg`);
  const text = svg.bytes.toString('utf8');
  assert.match(text, /^<svg[^>]*xmlns="http:\/\/www.w3.org\/2000\/svg"/);
  assert.match(text, /<\/svg>\s*$/);
  assert.ok(text.includes(title.replace(/&/g, '&amp;').replace(/</g, '&lt;')), 'the SVG carries the title');
  assert.ok((text.match(/<polyline/g) || []).length > 2, 'the SVG has lines');
  // It parses as a document in the browser too.
  const parsed = await page.evaluate((t) => new DOMParser().parseFromString(t, 'image/svg+xml').querySelector('parsererror') === null, text);
  assert.ok(parsed, 'the SVG is well-formed');

  const csv = await download(page, () => fig.$eval('.lb-btn-csv', (b) => b.click()));
  assert.equal(csv.name, `${id}-1.csv`);
  const lines = csv.bytes.toString('utf8').trim().split('\n');
  const header = lines[0].split(',');
  assert.ok(header.length >= 2, lines[0]);
  assert.match(header[0], /time/);
  assert.ok(lines.length > 1000, `${lines.length} rows: every sample, not the decimated line`);
  for (const row of lines.slice(1)) {
    const cells = row.split(',');
    assert.equal(cells.length, header.length, row);
    assert.ok(cells.every((c) => c === '' || Number.isFinite(Number(c))), row);
  }
  assert.deepEqual(problems, []);
  await page.close();
});

test('export my answers: a JSON file and a report with the figures as left', async () => {
  const { page, problems } = await open(site.browser.context, site.server.url + lab(), site.server.url);
  const vars = await values(page);
  // Answer the first exercise right, and move a slider, so the export has something to show.
  let answered;
  for (const ex of await page.$$('section.lb-exercise')) {
    const spec = JSON.parse(await ex.getAttribute('data-spec'));
    if (!spec.answer) continue;
    const v = await evaluate(page, spec.answer, vars);
    await ex.$eval('input.lb-answer-input', (i, v) => (i.value = v), String(v));
    await ex.$eval('button.lb-check', (b) => b.click());
    answered = { id: spec.id, value: String(v) };
    break;
  }
  const file = await download(page, () => page.click('button.lb-export'));
  assert.match(file.name, /-answers\.json$/);
  const json = JSON.parse(file.bytes.toString('utf8'));
  assert.equal(json.format, 'loopbook-answers/1');
  assert.equal(json.lab, lab().replace(/\.html$/, ''));
  assert.equal(json.exercises.length, (await page.$$('section.lb-exercise')).length);
  const rec = json.exercises.find((e) => e.id === answered.id);
  assert.equal(rec.answer, answered.value);
  assert.equal(rec.correct, true);
  assert.equal(rec.attempts, 1);
  assert.equal(json.figures.length, (await page.$$('figure.lb-figure')).length);
  assert.deepEqual(json.params, vars);
  // The report replaces the lab on screen and carries one image per chart.
  assert.ok(await page.isVisible('#lb-report'));
  assert.ok(!(await page.isVisible('article.lb-lab')));
  const charts = (await page.$$('article.lb-lab .lb-chart')).length;
  const images = await page.$$eval('#lb-report img', (is) => is.map((i) => i.getAttribute('src')));
  assert.ok(images.length >= charts, `${images.length} images for ${charts} charts`);
  assert.ok(images.every((s) => s.startsWith('data:image/png;base64,')));
  assert.ok((await page.textContent('#lb-report')).includes('correct (1 attempt)'));
  // Printing uses the print style sheet: the tools disappear.
  await page.emulateMedia({ media: 'print' });
  assert.ok(!(await page.isVisible('.lb-report-tools')));
  await page.emulateMedia({ media: 'screen' });
  await page.click('button.lb-back');
  assert.ok(await page.isVisible('article.lb-lab'));
  assert.deepEqual(problems, []);
  await page.close();
});
