// The recordings of a bench lab: a step run on the virtual bench is saved as CSV, JSON and
// MAT-file, and each file loaded back into the step experiment gives the live run's measurements
// exactly; the library lists every recording with its metadata, renames and deletes them (kept
// over a reload), saves them again and shows them in their experiment; a damaged or mismatched
// file is explained and changes nothing; the lab report carries each experiment's plot, results
// and measurements, also after a reload.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import { createRequire } from 'node:module';
import { open, useSite, download } from './helpers.mjs';

const site = useSite();
const AXE = fs.readFileSync(createRequire(import.meta.url).resolve('axe-core/axe.min.js'), 'utf8');

async function axe(page) {
  await page.evaluate(AXE);
  return page.evaluate(async () => {
    const r = await window.axe.run(document, { resultTypes: ['violations'] });
    return r.violations.map((v) => ({ id: v.id, help: v.help, nodes: v.nodes.map((n) => n.target.join(' ')).slice(0, 5) }));
  });
}
const STEP = '#exp-step-0-7';

async function run(page, id, timeout) {
  await page.click(`#exp-${id} .lb-experiment-run`);
  await page.waitForSelector(`#exp-${id} .lb-experiment-status[data-state="running"]`);
  await page.waitForSelector(`#exp-${id} .lb-experiment-status[data-state="done"]`, { timeout });
}

// The stored value of a measurement, as the page writes it (every digit of the f64).
const value = (page, name) => page.getAttribute(`tr[data-measurement="${name}"]`, 'data-value');

async function ready(page) {
  await page.waitForSelector('body[data-ready="true"]');
}

// Loads `file` into the step experiment and waits for its status to settle.
async function load(page, file) {
  // Before the first file the bench module is not loaded, and the section has no status yet.
  const before = await page.evaluate((sel) => document.querySelector(sel)?.textContent || '', `${STEP} .lb-experiment-status`);
  await page.setInputFiles(`${STEP} input[data-recording-import]`, file);
  await page.waitForFunction(
    ([sel, old]) => {
      const s = document.querySelector(sel);
      return s && s.textContent !== old && ['done', 'refused', 'failed'].includes(s.dataset.state);
    },
    [`${STEP} .lb-experiment-status`, before],
    { timeout: 20000 },
  );
  return {
    state: await page.getAttribute(`${STEP} .lb-experiment-status`, 'data-state'),
    text: await page.textContent(`${STEP} .lb-experiment-status`),
  };
}

async function openLibrary(page) {
  await page.click('[data-bench-library]');
  await page.waitForSelector('#lb-recordings[data-ready="true"]', { timeout: 20000 });
}

// The library's entries: name, state, experiment and metadata of each.
async function entries(page) {
  return page.$$eval('#lb-recordings .lb-recording', (lis) =>
    lis.map((li) => ({
      key: li.dataset.key,
      exp: li.dataset.exp,
      state: li.dataset.state,
      name: li.querySelector('.lb-recording-name').value,
      origin: li.querySelector('.lb-recording-origin')?.textContent || '',
      meta: Object.fromEntries([...li.querySelectorAll('dt')].map((dt) => [dt.textContent, dt.nextElementSibling.textContent])),
    })),
  );
}

const rows = (csv) => csv.split('\n').filter((l) => /^[0-9.-]/.test(l));

test('hexamotor-velocity.html: recordings saved, loaded back, listed, renamed, deleted and reported', async (t) => {
  const { page, problems } = await open(site.browser.context, site.server.url + 'hexamotor-velocity.html', site.server.url);
  await page.evaluate(
    () =>
      new Promise((r) => {
        localStorage.clear();
        const q = indexedDB.deleteDatabase('loopbook-recordings');
        q.onsuccess = q.onerror = q.onblocked = r;
      }),
  );
  await page.reload();
  await ready(page);
  await page.click('[data-bench-connect="virtual"]');
  await page.waitForSelector('.lb-bench-state[data-state="ready"]', { timeout: 20000 });
  await page.click('.lb-bench-arm');
  await page.waitForSelector('.lb-bench-armed[data-armed="true"]');
  // The step needs the dead zone, fed forward.
  await run(page, 'dead-zone-forward', 30000);
  await run(page, 'dead-zone-reverse', 30000);
  await run(page, 'step-0-7', 20000);
  const k = await value(page, 'K_step_07');
  const tau = await value(page, 'tau_step_07');
  t.diagnostic(`live step: K = ${k}, τ = ${tau}`);
  assert.ok(Number(k) > 2 && Number(tau) > 0.05, `K = ${k}, τ = ${tau}`);
  const files = {};
  for (const format of ['csv', 'json', 'mat']) {
    const f = await download(page, () => page.click(`${STEP} .lb-experiment-exports [data-format="${format}"]`));
    assert.equal(f.name, `hexamotor-velocity-step-0-7.${format}`);
    files[format] = f;
  }

  // The report: the step's plot, its results and measurements; the JSON has the measurements.
  const answers = await download(page, () => page.click('.lb-export'));
  const json = JSON.parse(answers.bytes.toString('utf8'));
  assert.equal(String(json.measurements.K_step_07), k);
  assert.equal(String(json.measurements.tau_step_07), tau);
  assert.ok(json.measurements.V_dead_pos > 0.2, JSON.stringify(json.measurements));
  const part = '#lb-report .lb-experiment-report[data-exp="step-0-7"]';
  await page.waitForSelector(part);
  assert.ok(await page.$(`${part} figure svg`), 'the plot is in the report as SVG');
  const results = await page.textContent(`${part} .lb-report-results`);
  for (const s of ['K_step_07', 'tau_step_07', 'y0', 'rad/s/V']) assert.ok(results.includes(s), results);
  assert.ok(await page.$('#lb-report .lb-experiment-report[data-exp="dead-zone-forward"] .lb-report-results'));
  assert.deepEqual(await axe(page), [], 'the report');
  await page.click('#lb-report .lb-back');

  // On a fresh visit (the measurements forgotten, no bench connected), each file loaded back
  // into the step experiment measures exactly what the live run measured.
  await page.evaluate(() => localStorage.removeItem('loopbook:v1:measured:hexamotor-velocity'));
  await page.reload();
  await ready(page);
  assert.equal(await value(page, 'K_step_07'), null);
  for (const format of ['csv', 'json', 'mat']) {
    const name = files[format].name;
    const r = await load(page, { name, mimeType: 'application/octet-stream', buffer: files[format].bytes });
    assert.equal(r.state, 'done', r.text);
    assert.ok(r.text.includes(`Loaded the file ${name}: K_step_07 = `), r.text);
    assert.equal(await value(page, 'K_step_07'), k, format);
    assert.equal(await value(page, 'tau_step_07'), tau, format);
  }
  assert.equal(await page.isVisible('.lb-bench-armed'), true, 'the bench bar came to life without connecting');
  assert.equal(await page.getAttribute('.lb-bench-state', 'data-state'), 'idle');
  const draws = Number((await page.getAttribute(`${STEP} .lb-chart`, 'data-draws')) || 0);
  assert.ok(draws > 0, 'the loaded recording is drawn');

  // A damaged file and a file of another experiment are explained; nothing changes.
  // Three runs and three files (each kept once its experiment took it).
  await page.waitForSelector('[data-bench-library][data-count="6"]');
  const count = '6';
  let r = await load(page, { name: 'broken.csv', mimeType: 'text/csv', buffer: Buffer.from('t,y\n0,1\n0.1,2\n') });
  assert.equal(r.state, 'refused');
  assert.ok(r.text.startsWith('Not loaded: broken.csv: the header `t,y` has no columns'), r.text);
  const other = files.csv.bytes.toString('utf8').replace('\n# experiment: step-0-7\n', '\n# experiment: sweep\n');
  r = await load(page, { name: 'partner.csv', mimeType: 'text/csv', buffer: Buffer.from(other) });
  assert.equal(r.state, 'refused');
  assert.match(r.text, /is of the experiment `sweep`, not of “Step 0 → 7 V at t = 1 s”/);
  const five = files.csv.bytes.toString('utf8').replace('\n# signal.final: 7\n', '\n# signal.final: 5\n');
  r = await load(page, { name: 'five.csv', mimeType: 'text/csv', buffer: Buffer.from(five) });
  assert.equal(r.state, 'refused');
  assert.match(r.text, /signal is a step 0 → 5 at 1 s, but this experiment runs a step 0 → 7 at 1 s/);
  assert.equal(await value(page, 'K_step_07'), k);
  assert.equal(await page.getAttribute('[data-bench-library]', 'data-count'), count);

  // The library: every run and every loaded file, newest first, with what ran and where.
  await openLibrary(page);
  let list = await entries(page);
  assert.equal(list.length, 6, JSON.stringify(list.map((e) => e.name)));
  const live = list.find((e) => e.exp === 'step-0-7' && e.state === 'complete');
  assert.ok(live, 'the live step is listed');
  assert.equal(live.name, 'Step 0 → 7 V at t = 1 s');
  assert.equal(live.meta.bench, 'virtual bench');
  assert.match(live.meta.firmware, /^0\.2\.0, protocol \d+$/);
  assert.equal(live.meta['sample rate'], '200 Hz');
  assert.equal(live.meta.signal, 'step 0 → 7 at 1 s');
  assert.match(live.meta.gains, /^kp = 0, ki = 0, feed-forward \+0\.3\d* \/ −0\.\d+ V$/);
  assert.match(live.meta.length, /^5\.\d* s, \d+ samples$/);
  const imported = list.filter((e) => e.state === 'imported');
  assert.deepEqual(imported.map((e) => e.origin).sort(), [
    'loaded from the file hexamotor-velocity-step-0-7.csv',
    'loaded from the file hexamotor-velocity-step-0-7.json',
    'loaded from the file hexamotor-velocity-step-0-7.mat',
  ]);
  assert.equal(list.filter((e) => e.exp.startsWith('dead-zone')).length, 2);
  assert.deepEqual(await axe(page), [], 'the open library');

  // Renamed and deleted, over a reload.
  const li = (key) => `#lb-recordings .lb-recording[data-key="${key}"]`;
  await page.fill(`${li(live.key)} .lb-recording-name`, 'My first step');
  await page.click(`${li(live.key)} [data-rename]`);
  await page.waitForFunction(() => /Renamed/.test(document.querySelector('.lb-recordings-message').textContent));
  const gone = imported.find((e) => e.origin.endsWith('.json'));
  await page.click(`${li(gone.key)} [data-delete]`);
  await page.waitForSelector(li(gone.key), { state: 'detached' });
  await page.reload();
  await ready(page);
  await page.waitForSelector('[data-bench-library][data-count="5"]');
  await openLibrary(page);
  list = await entries(page);
  assert.equal(list.length, 5);
  assert.equal(list.find((e) => e.key === live.key).name, 'My first step');
  assert.equal(list.find((e) => e.key === gone.key), undefined);

  // Saved again from the library: the same samples, under its new name.
  const again = await download(page, () => page.click(`${li(live.key)} [data-format="csv"]`));
  assert.equal(again.name, 'hexamotor-velocity-step-0-7.csv');
  const text = again.bytes.toString('utf8');
  assert.match(text, /\n# label: My first step\n/);
  assert.deepEqual(rows(text), rows(files.csv.bytes.toString('utf8')));
  const mat = await download(page, () => page.click(`${li(live.key)} [data-format="mat"]`));
  assert.equal(mat.bytes.subarray(0, 19).toString('latin1'), 'MATLAB 5.0 MAT-file');
  assert.ok(mat.bytes.includes(Buffer.from('ScopeData')));

  // The report after a reload: the experiments' parts come from the library.
  await page.reload();
  await ready(page);
  await download(page, () => page.click('.lb-export'));
  await page.waitForSelector(`${part} figure svg`, { timeout: 20000 });
  assert.ok((await page.textContent(`${part} .lb-report-meta`)).includes('the recording “'));
  await page.click('#lb-report .lb-back');

  // A run made while the list is open joins it.
  await page.click('[data-bench-connect="virtual"]');
  await page.waitForSelector('.lb-bench-state[data-state="ready"]', { timeout: 20000 });
  await page.click('.lb-bench-arm');
  await page.waitForSelector('.lb-bench-armed[data-armed="true"]');
  await openLibrary(page);
  await run(page, 'dead-zone-forward', 30000);
  await page.waitForFunction(() => document.querySelectorAll('#lb-recordings .lb-recording').length === 6, null, { timeout: 10000 });
  await page.waitForSelector('[data-bench-library][data-count="6"]');

  // Shown again in its experiment: drawn and analysed as the live run was.
  await page.evaluate(() => localStorage.removeItem('loopbook:v1:measured:hexamotor-velocity'));
  await page.reload();
  await ready(page);
  await openLibrary(page);
  await page.click(`${li(live.key)} [data-show]`);
  await page.waitForSelector(`${STEP} .lb-experiment-status[data-state="done"]`);
  assert.match(await page.textContent(`${STEP} .lb-experiment-status`), /Loaded the recording “My first step”/);
  assert.equal(await value(page, 'K_step_07'), k);
  assert.equal(await value(page, 'tau_step_07'), tau);

  // A full disk is said, not swallowed: the file is analysed, but not kept.
  const before = await page.getAttribute('[data-bench-library]', 'data-count');
  await page.evaluate(() => {
    IDBObjectStore.prototype.put = () => {
      throw new DOMException('the quota for this site is used up', 'QuotaExceededError');
    };
  });
  await load(page, { name: files.json.name, mimeType: 'application/json', buffer: files.json.bytes });
  await page.waitForFunction(() => /not kept in this browser's library: the quota for this site is used up/.test(document.querySelector('#exp-step-0-7 .lb-experiment-status').textContent));
  assert.equal(await value(page, 'K_step_07'), k);
  assert.equal(await page.getAttribute('[data-bench-library]', 'data-count'), before);
  assert.deepEqual(problems, []);
  await page.close();
});
