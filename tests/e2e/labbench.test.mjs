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

// The model the rows of the sweep should follow: K/(τs + 1) seen through the board's
// 1/(0.05 s + 1) velocity filter.
function modelPoint(w) {
  const mag = K / Math.hypot(1, w * TAU) / Math.hypot(1, w * 0.05);
  const phase = -(Math.atan(w * TAU) + Math.atan(w * 0.05)) * (180 / Math.PI);
  return { db: 20 * Math.log10(mag), phase };
}

test('hexamotor-velocity.html: the whole in-lab procedure on the virtual bench', async (t) => {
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

  // 1. Motor test, both ways at full voltage.
  await run(page, 'full-forward', 20000);
  await run(page, 'full-reverse', 20000);
  const wPos = await measured(page, 'w_full_pos');
  const wNeg = await measured(page, 'w_full_neg');
  t.diagnostic(`motor test: ${wPos} rad/s at +12 V, ${wNeg} rad/s at −12 V`);
  for (const w of [wPos, -wNeg]) assert.ok(Math.abs(w - K * (12 - 0.28)) < 0.08 * K * 12, `full speed ${w}`);

  // 2. Dead zone each way.
  await run(page, 'dead-zone-forward', 30000);
  await run(page, 'dead-zone-reverse', 30000);
  const pos = await measured(page, 'V_dead_pos');
  const neg = await measured(page, 'V_dead_neg');
  t.diagnostic(`dead zone: +${pos} V, ${neg} V`);
  for (const v of [pos, -neg]) {
    assert.ok(Math.abs(v - STICTION) <= RIPPLE + 0.05, `breakaway ${v} V, stiction ${STICTION} ± ${RIPPLE} V`);
  }

  // 3. Both steps, with that dead zone fed forward: K and τ within 5 %, and within 10 % of
  // each other (the handout's consistency check).
  await run(page, 'step-0-7', 20000);
  await run(page, 'step-2-9', 20000);
  const k = await measured(page, 'K_step_07');
  const tau = await measured(page, 'tau_step_07');
  const k29 = await measured(page, 'K_step_29');
  const tau29 = await measured(page, 'tau_step_29');
  t.diagnostic(`steps: K = ${k}, τ = ${tau} (0 → 7 V); K = ${k29}, τ = ${tau29} (2 → 9 V)`);
  for (const [kk, tt] of [[k, tau], [k29, tau29]]) {
    assert.ok(Math.abs(kk - K) < 0.05 * K, `K = ${kk}`);
    assert.ok(Math.abs(tt - TAU) < 0.05 * TAU, `τ = ${tt}`);
  }
  assert.match(await page.textContent('#exp-step-0-7 .lb-experiment-status'), /K_step_07 = /);
  // The exercise checks the student's theory against their own K, right away.
  const ess = 15 / (1 + k);
  await page.fill('#ex-own-ess-theory input.lb-answer-input', ess.toFixed(4));
  await page.click('#ex-own-ess-theory button.lb-check');
  assert.equal(await page.getAttribute('#ex-own-ess-theory', 'data-result'), 'right');

  // 4. The sweep: one table row per frequency, each within 0.5 dB and 5° of model × filter,
  // drawn on Bode axes; the fitted τ agrees with the steps'.
  await run(page, 'sweep', 60000);
  const rows = await page.$$eval('#exp-sweep tr[data-w]', (trs) =>
    trs.map((tr) => ({ w: Number(tr.dataset.w), db: Number(tr.dataset.gainDb), phase: Number(tr.dataset.phaseDeg) })),
  );
  assert.deepEqual(rows.map((r) => r.w), [2, 4, 7, 10, 15, 20, 30]);
  for (const r of rows) {
    const m = modelPoint(r.w);
    t.diagnostic(`ω = ${r.w}: ${r.db.toFixed(3)} dB (model ${m.db.toFixed(3)}), ${r.phase.toFixed(2)}° (model ${m.phase.toFixed(2)})`);
    assert.ok(Math.abs(r.db - m.db) < 0.5, `gain at ${r.w} rad/s`);
    assert.ok(Math.abs(r.phase - m.phase) < 5, `phase at ${r.w} rad/s`);
  }
  assert.equal(await page.locator('#exp-sweep .lb-experiment-bode canvas').count() >= 2, true);
  const tauSweep = await measured(page, 'tau_sweep');
  t.diagnostic(`sweep: K = ${await measured(page, 'K_sweep')}, τ = ${tauSweep}`);
  assert.ok(Math.abs(tauSweep - TAU) < 0.1 * TAU, `τ from the sweep ${tauSweep}`);

  // 5. Unity feedback: e_ss within 5 % of r/(1 + K·Kp) with the motor's K (friction fed forward).
  await run(page, 'unity-feedback', 20000);
  const essP1 = await measured(page, 'ess_p1');
  t.diagnostic(`unity feedback: e_ss = ${essP1}, theory ${15 / (1 + K)}`);
  assert.ok(Math.abs(essP1 - 15 / (1 + K)) < 0.05 * (15 / (1 + K)), `e_ss = ${essP1}`);

  // 6. PI: the first pulse is read with the block's gains (peak and settling marked), and the
  // gains move while it runs without restarting it.
  const kp = '#exp-pi-loop input.lb-experiment-kp-input';
  const ki = '#exp-pi-loop input.lb-experiment-ki-input';
  assert.equal(await page.inputValue(kp), '0.5');
  assert.equal(await page.inputValue(ki), '12');
  await page.click('#exp-pi-loop .lb-experiment-run');
  await page.waitForSelector('#exp-pi-loop .lb-experiment-status[data-state="running"]');
  // In the second pulse's plateau (5 to 7 s), where the integral holds most of the voltage.
  await page.waitForFunction(() => /Running… (5\.[5-9]|6(\.[0-4])?) of/.test(document.querySelector('#exp-pi-loop .lb-experiment-status').textContent), null, { timeout: 15000, polling: 20 });
  await page.$eval(ki, (i) => {
    i.value = '20';
    i.dispatchEvent(new Event('input', { bubbles: true }));
  });
  await page.waitForFunction(() => /Ki = 20 V\/rad since t = /.test(document.querySelector('#exp-pi-loop .lb-experiment-status').textContent));
  await page.waitForSelector('#exp-pi-loop .lb-experiment-status[data-state="done"]', { timeout: 20000 });
  const tp = await measured(page, 'tpeak_pi');
  const os = await measured(page, 'os_pi');
  t.diagnostic(`PI: t_peak = ${tp} s, overshoot ${os} %, t_settle = ${await measured(page, 'tsettle_pi')} s`);
  assert.ok(tp > 0.05 && tp < 0.5, `t_peak ${tp}`);
  assert.ok(os > 0 && os < 60, `overshoot ${os}`);
  const pi = await download(page, () => page.click('#exp-pi-loop [data-format="csv"]'));
  const piRows = pi.bytes.toString('utf8').split('\n').filter((l) => /^[0-9.]/.test(l)).map((l) => l.split(',').map(Number));
  // The voltage never jumps by more than a PWM-and-ripple step while the loop holds a plateau.
  const held = piRows.filter((r) => r[4] === 15);
  let jump = 0;
  for (let n = 1; n < held.length; n++) if (held[n][0] - held[n - 1][0] < 0.011) jump = Math.max(jump, Math.abs(held[n][1] - held[n - 1][1]));
  t.diagnostic(`PI: largest voltage step on a plateau ${jump} V`);
  assert.ok(jump < 3, `largest voltage step on a plateau ${jump} V`);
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
