// The bench on a lab page: the HexaMotor chapter's in-lab experiments run on the virtual bench
// through the page (connect, arm, run), and what they measure is the motor's own: the dead zone
// each way, then K and τ of a step with that dead zone fed forward. The bench module loads
// only on connecting; the measurements survive a reload; Stop and Esc halt a run.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { open, useSite, download } from './helpers.mjs';

const site = useSite();
// The virtual motor's numbers (crates/virtual-bench/src/hexamotor.rs).
const K = 2.42;
const TAU = 0.0705;
const STICTION = 0.32;
const RIPPLE = 0.04;

async function run(page, id, timeout) {
  await page.click(`#exp-${id} .lb-experiment-run`);
  await page.waitForSelector(`#exp-${id} .lb-experiment-status[data-state="running"]`);
  await page.waitForSelector(`#exp-${id} .lb-experiment-status[data-state="done"]`, { timeout });
}

async function measured(page, name) {
  return Number(await page.getAttribute(`tr[data-measurement="${name}"]`, 'data-value'));
}

test('hexamotor-velocity.html: the dead zone and a step measured on the virtual bench', async (t) => {
  const { page, problems } = await open(site.browser.context, site.server.url + 'hexamotor-velocity.html', site.server.url);
  const wasm = [];
  page.on('request', (r) => {
    if (r.url().endsWith('.wasm')) wasm.push(r.url().split('/').pop());
  });
  await page.evaluate(() => localStorage.clear());
  assert.equal(await page.isVisible('.lb-bench-bar'), true);
  assert.equal(wasm.length, 0, 'nothing more loads before connecting');
  await page.click('[data-bench-connect="virtual"]');
  await page.waitForSelector('.lb-bench-state[data-state="ready"]', { timeout: 20000 });
  assert.deepEqual(wasm, ['loopbook_bench_bg.wasm']);
  assert.match(await page.textContent('.lb-bench-device'), /firmware 0\.2\.0/);
  // Nothing runs disarmed.
  assert.equal(await page.isDisabled('#exp-dead-zone-forward .lb-experiment-run'), true);
  await page.click('.lb-bench-arm');
  await page.waitForSelector('.lb-bench-armed[data-armed="true"]');

  await run(page, 'dead-zone-forward', 30000);
  await run(page, 'dead-zone-reverse', 30000);
  const pos = await measured(page, 'V_dead_pos');
  const neg = await measured(page, 'V_dead_neg');
  t.diagnostic(`dead zone: +${pos} V, ${neg} V`);
  for (const v of [pos, -neg]) {
    assert.ok(Math.abs(v - STICTION) <= RIPPLE + 0.05, `breakaway ${v} V, stiction ${STICTION} ± ${RIPPLE} V`);
  }
  // The step runs with that dead zone fed forward.
  await run(page, 'step-0-7', 20000);
  const k = await measured(page, 'K_step_07');
  const tau = await measured(page, 'tau_step_07');
  t.diagnostic(`step 0 → 7 V: K = ${k}, τ = ${tau}`);
  assert.ok(Math.abs(k - K) < 0.05 * K, `K = ${k}`);
  assert.ok(Math.abs(tau - TAU) < 0.05 * TAU, `τ = ${tau}`);
  assert.match(await page.textContent('#exp-step-0-7 .lb-experiment-status'), /K_step_07 = /);
  // The exercise checks the student's theory against their own K, right away.
  const ess = 15 / (1 + k);
  await page.fill('#ex-own-ess-theory input.lb-answer-input', ess.toFixed(4));
  await page.click('#ex-own-ess-theory button.lb-check');
  assert.equal(await page.getAttribute('#ex-own-ess-theory', 'data-result'), 'right');
  await page.fill('#ex-own-ess-theory input.lb-answer-input', (15 / (1 + K * 1.2)).toFixed(4));
  await page.click('#ex-own-ess-theory button.lb-check');
  assert.equal(await page.getAttribute('#ex-own-ess-theory', 'data-result'), 'wrong');
  const draws = Number((await page.getAttribute('#exp-step-0-7 .lb-chart', 'data-draws')) || 0);
  assert.ok(draws > 0, 'the recording is drawn');
  // With the fitted model over it, driven by the recorded voltage.
  const alt = await page.getAttribute('#exp-step-0-7 canvas.lb-plot', 'aria-label');
  assert.match(alt, /model K_step_07\/\(tau_step_07\*s \+ 1\)/, alt);
  assert.doesNotMatch(await page.textContent('.lb-bench-message'), /not drawn/);

  // The recording saves as CSV and as a MAT-file holding ScopeData (read back by scipy in the
  // recording crate's tests), named after the lab and the experiment.
  const csv = await download(page, () => page.click('#exp-step-0-7 [data-format="csv"]'));
  assert.equal(csv.name, 'hexamotor-velocity-step-0-7.csv');
  const text = csv.bytes.toString('utf8');
  assert.match(text, /^# format: loopbook-recording\n/);
  assert.match(text, /\n# experiment: step-0-7\n/);
  assert.match(text, /\n# source: virtual\n/);
  assert.match(text, /\nt_s,u_V,count,velocity_rad_s,setpoint,velocity_filtered_rad_s\n/);
  const mat = await download(page, () => page.click('#exp-step-0-7 [data-format="mat"]'));
  assert.equal(mat.name, 'hexamotor-velocity-step-0-7.mat');
  assert.equal(mat.bytes.subarray(0, 19).toString('latin1'), 'MATLAB 5.0 MAT-file');
  assert.ok(mat.bytes.includes(Buffer.from('ScopeData')), 'the MAT-file holds ScopeData');

  // Stop halts a run; Esc does too. Neither measures anything.
  await page.click('#exp-sweep .lb-experiment-run');
  await page.waitForSelector('#exp-sweep .lb-experiment-status[data-state="running"]');
  await page.click('.lb-bench-stop');
  await page.waitForSelector('#exp-sweep .lb-experiment-status[data-state="stopped"]');
  await page.click('#exp-unity-feedback .lb-experiment-run');
  await page.waitForSelector('#exp-unity-feedback .lb-experiment-status[data-state="running"]');
  await page.keyboard.press('Escape');
  await page.waitForSelector('#exp-unity-feedback .lb-experiment-status[data-state="stopped"]');
  assert.equal(await page.getAttribute('tr[data-measurement="ess_p1"] .lb-measured', 'data-value'), null);

  // A reload keeps what was measured, before any bench is connected.
  await page.reload();
  await page.waitForSelector('body[data-ready="true"]');
  assert.ok(Math.abs((await measured(page, 'K_step_07')) - k) < 1e-12);
  assert.match(await page.textContent('tr[data-measurement="V_dead_pos"] .lb-measured'), /^0\.3\d*/);
  assert.deepEqual(problems, []);
  await page.close();
});

test('hexamotor-velocity.html: an experiment that needs an earlier measurement says so', async () => {
  const { page, problems } = await open(site.browser.context, site.server.url + 'hexamotor-velocity.html', site.server.url);
  await page.evaluate(() => localStorage.clear());
  await page.reload();
  await page.waitForSelector('body[data-ready="true"]');
  await page.click('[data-bench-connect="virtual"]');
  await page.waitForSelector('.lb-bench-state[data-state="ready"]', { timeout: 20000 });
  await page.click('.lb-bench-arm');
  await page.waitForSelector('.lb-bench-armed[data-armed="true"]');
  await page.click('#exp-step-0-7 .lb-experiment-run');
  await page.waitForSelector('#exp-step-0-7 .lb-experiment-status[data-state="refused"]');
  assert.match(await page.textContent('#exp-step-0-7 .lb-experiment-status'), /V_dead_pos/);
  // So does an exercise that compares with a measurement not made yet.
  await page.fill('#ex-own-ess-theory input.lb-answer-input', '4.4');
  await page.click('#ex-own-ess-theory button.lb-check');
  assert.match(await page.textContent('#ex-own-ess-theory .lb-feedback'), /your own measurement `K_step_07`: run its experiment/);
  assert.deepEqual(problems, []);
  await page.close();
});

test('hexamotor-velocity.html: in the motor test the voltage moves while the motor turns', async () => {
  const { page, problems } = await open(site.browser.context, site.server.url + 'hexamotor-velocity.html', site.server.url);
  await page.click('[data-bench-connect="virtual"]');
  await page.waitForSelector('.lb-bench-state[data-state="ready"]', { timeout: 20000 });
  await page.click('.lb-bench-arm');
  await page.waitForSelector('.lb-bench-armed[data-armed="true"]');
  const slider = '#exp-full-forward input.lb-experiment-level-input';
  assert.equal(await page.inputValue(slider), '12');
  await page.click('#exp-full-forward .lb-experiment-run');
  await page.waitForSelector('#exp-full-forward .lb-experiment-status[data-state="running"]');
  await page.waitForTimeout(800);
  await page.$eval(slider, (i) => {
    i.value = '6';
    i.dispatchEvent(new Event('input', { bubbles: true }));
  });
  assert.match(await page.textContent('#exp-full-forward .lb-experiment-level-value'), /^6 V$/);
  await page.waitForSelector('#exp-full-forward .lb-experiment-status[data-state="done"]', { timeout: 20000 });
  const csv = await download(page, () => page.click('#exp-full-forward [data-format="csv"]'));
  const rows = csv.bytes.toString('utf8').split('\n').filter((l) => /^[0-9.]/.test(l)).map((l) => l.split(','));
  const levels = new Set(rows.map((r) => Number(r[4])));
  assert.ok(levels.has(12) && levels.has(6), `setpoints ${[...levels]}`);
  // The last samples turn at the 6 V speed, K·(6 − 0.28) (8-bit PWM: 6.024 V).
  const tail = rows.slice(-20).map((r) => Number(r[5]));
  const mean = tail.reduce((a, b) => a + b, 0) / tail.length;
  assert.ok(Math.abs(mean - K * (6.024 - 0.28)) < 0.1 * K * 6, `speed at 6 V: ${mean}`);
  assert.ok((await measured(page, 'w_full_pos')) > 1.5 * mean, 'the largest speed is the 12 V one');
  assert.deepEqual(problems, []);
  await page.close();
});

test('hexamotor-velocity.html: a run cut short by a reload is kept and offered again', async () => {
  const { page, problems } = await open(site.browser.context, site.server.url + 'hexamotor-velocity.html', site.server.url);
  await page.click('[data-bench-connect="virtual"]');
  await page.waitForSelector('.lb-bench-state[data-state="ready"]', { timeout: 20000 });
  await page.click('.lb-bench-arm');
  await page.waitForSelector('.lb-bench-armed[data-armed="true"]');
  await page.click('#exp-dead-zone-forward .lb-experiment-run');
  await page.waitForSelector('#exp-dead-zone-forward .lb-experiment-status[data-state="running"]');
  await page.waitForTimeout(3000);
  // The tab goes away mid-run (here: a reload).
  await page.reload();
  await page.waitForSelector('body[data-ready="true"]');
  await page.waitForSelector('.lb-bench-recovered', { timeout: 10000 });
  const samples = Number(await page.getAttribute('.lb-bench-recovered', 'data-samples'));
  // 3 s at 200 Hz, less at most the batch in flight (20 ms of pumping).
  assert.ok(samples >= 540, `${samples} samples kept`);
  assert.match(await page.textContent('.lb-bench-recovered'), /Dead zone forwards/);
  const csv = await download(page, () => page.click('.lb-bench-recovered [data-format="csv"]'));
  assert.equal(csv.name, 'hexamotor-velocity-dead-zone-forward-recovered.csv');
  const text = csv.bytes.toString('utf8');
  assert.match(text, /\n# notes: recovered from the browser's journal/);
  assert.match(text, /\n# signal\.kind: ramp\n/);
  const rows = text.split('\n').filter((l) => /^[0-9.]/.test(l));
  assert.equal(rows.length, samples);
  const mat = await download(page, () => page.click('.lb-bench-recovered [data-format="mat"]'));
  assert.equal(mat.bytes.subarray(0, 19).toString('latin1'), 'MATLAB 5.0 MAT-file');
  // Discarded, it is not offered again.
  await page.click('.lb-bench-recovered [data-discard]');
  await page.waitForSelector('.lb-bench-recovered', { state: 'detached' });
  await page.reload();
  await page.waitForSelector('body[data-ready="true"]');
  await page.waitForTimeout(500);
  assert.equal(await page.$('.lb-bench-recovered'), null);
  assert.deepEqual(problems, []);
  await page.close();
});
