// The workbench: a valid system drives the figures and the numbers; an invalid expression shows
// the message with a caret and breaks nothing; a measured CSV (in any dialect) is overlaid.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { open, draws, waitForDraw, snapshot, pixelsChanged, useSite } from './helpers.mjs';

const site = useSite();

test('an invalid expression shows the message and does not break the page', async () => {
  const { page, problems } = await open(site.browser.context, site.server.url + 'workbench.html', site.server.url);
  const box = await page.$('textarea.lb-wb-input');
  const chart = await page.$('figure.lb-figure .lb-chart');
  const plot = await chart.$('canvas.lb-plot');
  assert.ok(!(await page.isVisible('pre.lb-wb-error')));
  assert.match(await page.textContent('dl.lb-wb-facts'), /bandwidth/);
  // Nothing is graded here: no student ID or export bar, and the title is not repeated.
  assert.equal(await page.$('.lb-toolbar'), null);
  const headings = await page.$$eval('h1', (hs) => hs.map((h) => h.textContent.trim()));
  assert.equal(new Set(headings).size, headings.length, `repeated headings: ${headings}`);

  const n = await draws(chart);
  await box.fill('feedback(2.42/(0.0705*s + 1), 1');
  const error = await page.textContent('pre.lb-wb-error');
  assert.ok(await page.isVisible('pre.lb-wb-error'));
  const [line, caret] = error.split('\n');
  assert.equal(line, 'feedback(2.42/(0.0705*s + 1), 1');
  assert.match(caret, /^ *\^ /, error);
  assert.ok(caret.indexOf('^') >= 30, `the caret points at the end: ${error}`);
  // The figures keep the last system that worked.
  assert.equal(await draws(chart), n);

  await box.fill('G = 7/s^2; feedback(series(2.82 + 0.897*s/(0.01*s + 1), G), 1)');
  await waitForDraw(page, chart, n);
  assert.ok(!(await page.isVisible('pre.lb-wb-error')));
  assert.match(await page.textContent('dl.lb-wb-facts'), /stable\s*yes/);

  for (const bad of ['1/', 'tf([1], [0])', 'zzz + 1', ')'.repeat(500), 's^100000', '1e999*s']) {
    await box.fill(bad);
    assert.ok(await page.isVisible('pre.lb-wb-error'), `no message for ${bad.slice(0, 20)}`);
  }
  // A system the language accepts but a figure cannot simulate is explained on that figure.
  await box.fill('(s + 1)/1');
  assert.ok(!(await page.isVisible('pre.lb-wb-error')));
  await page.waitForSelector('figure.lb-figure[data-error="true"] .lb-figure-error');
  assert.match(await page.textContent('figure.lb-figure[data-error="true"] .lb-figure-error'), /improper/);
  await page.click('button.lb-wb-reset');
  assert.ok(!(await page.isVisible('pre.lb-wb-error')));
  assert.deepEqual(problems, []);
  await page.close();
});

test('a measured CSV is drawn over the model with its own step characteristics', async () => {
  const { page, problems } = await open(site.browser.context, site.server.url + 'workbench.html', site.server.url);
  const fig = await page.$('figure.lb-figure:has(input.lb-csv-file)');
  const chart = await fig.$('.lb-chart');
  const plot = await chart.$('canvas.lb-plot');
  await snapshot(page, plot, 'csv');
  const rows = ['t,u,y'];
  for (let k = 0; k <= 200; k++) {
    const t = k * 0.005;
    rows.push(`${t},7,${(16.1 * (1 - Math.exp(-t / 0.08))).toFixed(4)}`);
  }
  const n = await draws(chart);
  await (await fig.$('input.lb-csv-file')).setInputFiles({ name: 'bench-run.csv', mimeType: 'text/csv', buffer: Buffer.from(rows.join('\n')) });
  await waitForDraw(page, chart, n);
  assert.match(await fig.textContent('.lb-notes'), /measured: final value/);
  assert.ok((await pixelsChanged(page, plot, 'csv')) > 200);
  // A broken file is explained, not thrown.
  await (await fig.$('input.lb-csv-file')).setInputFiles({ name: 'broken.csv', mimeType: 'text/csv', buffer: Buffer.from('t,y\n0,1\nabc,2\n') });
  await page.waitForFunction((f) => f.getAttribute('data-error') === 'true', fig);
  assert.match(await fig.textContent('.lb-figure-error'), /broken\.csv: row 2 \(line 3\), column 1 \(`t`\): `abc` is not a number/);
  assert.deepEqual(problems, []);
  await page.close();
});

test('a spreadsheet export with semicolons and decimal commas is read, and what was detected is shown', async () => {
  const { page, problems } = await open(site.browser.context, site.server.url + 'workbench.html', site.server.url);
  const fig = await page.$('figure.lb-figure:has(input.lb-csv-file)');
  const chart = await fig.$('.lb-chart');
  const plot = await chart.$('canvas.lb-plot');
  await snapshot(page, plot, 'semi');
  // As a spreadsheet program in a decimal-comma locale saves it: BOM, quoted names, `;`, CRLF.
  const rows = ['\ufeff"Zeit (s)";"Drehzahl (rad/s)"'];
  for (let k = 0; k <= 400; k++) {
    const t = k * 0.005;
    rows.push(`${t.toFixed(3)};${(16.1 * (1 - Math.exp(-t / 0.08))).toFixed(4)}`.replaceAll('.', ','));
  }
  const n = await draws(chart);
  await (await fig.$('input.lb-csv-file')).setInputFiles({ name: 'messung.csv', mimeType: 'text/csv', buffer: Buffer.from(rows.join('\r\n')) });
  await waitForDraw(page, chart, n);
  const notes = await fig.textContent('.lb-notes');
  assert.match(notes, /imported messung\.csv: separator ';', decimal comma, header `Zeit \(s\);Drehzahl \(rad\/s\)`, 401 rows/);
  // The measured step: 16.1 rad/s at the end, as written in the file.
  assert.match(notes, /measured: final value 16\.1/);
  assert.ok((await pixelsChanged(page, plot, 'semi')) > 200);
  assert.equal(await fig.getAttribute('data-error'), null);
  // Files that are not text are explained too.
  await (await fig.$('input.lb-csv-file')).setInputFiles({ name: 'run.xlsx', mimeType: 'application/octet-stream', buffer: Buffer.from([0x50, 0x4b, 3, 4, 0, 0, 0, 0]) });
  await page.waitForFunction((f) => f.getAttribute('data-error') === 'true', fig);
  assert.match(await fig.textContent('.lb-figure-error'), /run\.xlsx is a spreadsheet, not a text file; export the sheet as CSV first/);
  assert.deepEqual(problems, []);
  await page.close();
});
