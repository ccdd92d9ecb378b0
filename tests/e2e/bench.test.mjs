// The bench page (bench.html, the lab `labs/bench/` with a free-form experiment): (a) the
// virtual bench end to end, a 0 → 7 V step recorded, fitted and exported, at 200 Hz and at
// 1 kHz; a slow ramp that breaks the shaft loose; (b) a fake Web Serial port that speaks the
// real protocol, with garbage, a frame with a bad CRC and then a pulled cable (read() rejects
// with NetworkError) in the middle of a run: nothing received is lost and the page never
// throws; (c) a port allowed before is reconnected without the chooser, and only one tab at a
// time holds it; (d) without Web Serial the bar says why and still offers the virtual bench.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { open, download, useSite, DIST } from './helpers.mjs';

// The HexaMotor rig's model (docs/platform-notes.md, "The HexaMotor bench"; the virtual motor
// in crates/virtual-bench/src/hexamotor.rs): the fitted K and τ must be within 10 % of these.
const K = 2.42;
const TAU = 0.0705;
const STICTION = 0.32;
const RIPPLE = 0.04;

const site = useSite();
const FREE = '#exp-free';

/// Opens the bench page in a new tab of the shared browser, with `init` run before the page's
/// scripts (a fake Web Serial, say).
async function openBench(t, init, arg) {
  const page = await site.browser.context.newPage();
  const problems = [];
  page.on('console', (msg) => {
    if (msg.type() === 'error') problems.push(`console.error: ${msg.text()}`);
    if (msg.type() === 'warning') t.diagnostic(`console.warn: ${msg.text()}`);
  });
  page.on('pageerror', (err) => problems.push(`pageerror: ${err.message}`));
  if (init) await page.addInitScript(init, arg);
  await page.goto(site.server.url + 'bench.html');
  await page.waitForSelector('body[data-ready="true"]', { timeout: 30000 });
  return { page, problems };
}

async function connectVirtual(page) {
  await page.click('[data-bench-connect="virtual"]');
  await page.waitForSelector('.lb-bench-state[data-state="ready"]', { timeout: 20000 });
}

async function arm(page) {
  await page.click('.lb-bench-arm');
  await page.waitForSelector('.lb-bench-armed[data-armed="true"]');
}

/// Runs the free-form experiment as the form stands and waits for its end (`state`).
async function runFree(page, state = 'done', timeout = 30000) {
  await page.click(`${FREE} .lb-experiment-run`);
  await page.waitForSelector(`${FREE} .lb-experiment-status[data-state="running"]`);
  await page.waitForSelector(`${FREE} .lb-experiment-status[data-state="${state}"]`, { timeout });
}

async function measured(page, name) {
  return Number(await page.getAttribute(`tr[data-measurement="${name}"]`, 'data-value'));
}

/// Waits until the link has delivered at least `n` samples.
async function waitForSamples(page, n, timeout = 20000) {
  await page.waitForFunction(
    (n) => Number(document.querySelector('.lb-bench-counters').dataset.samples || 0) >= n,
    n,
    { timeout },
  );
}

const samplesSoFar = async (page) => Number((await page.getAttribute('.lb-bench-counters', 'data-samples')) || 0);

/// The data rows of an exported CSV (`t_s,u_V,count,velocity_rad_s,setpoint,…`).
function csvRows(bytes, minRows) {
  const text = bytes.toString('utf8');
  assert.match(text, /^# format: loopbook-recording\n/);
  assert.match(text, /\nt_s,u_V,count,velocity_rad_s,setpoint/);
  const rows = text.split('\n').filter((l) => /^[0-9.-]/.test(l)).map((l) => l.split(','));
  assert.ok(rows.length >= minRows, `${rows.length} rows`);
  let last = -Infinity;
  for (const r of rows) {
    const t = Number(r[0]);
    assert.ok(t > last, `time goes forward (${t} after ${last})`);
    last = t;
    assert.ok(Number.isInteger(Number(r[2])), `count ${r[2]}`);
    assert.ok(r[3] === '' || Number.isFinite(Number(r[3])), `velocity ${r[3]}`);
  }
  return rows;
}

test('virtual bench: connect, arm, record a 0 → 7 V step, fit K and τ, export', async (t) => {
  const { page, problems } = await openBench(t);
  await page.evaluate(() => localStorage.clear());
  // The page is an ordinary bench lab: the bar, a free-form run and the ready-made ones.
  assert.equal(await page.isVisible('.lb-bench-bar'), true);
  assert.equal(await page.$$eval('section.lb-experiment', (s) => s.length), 7);
  assert.equal(await page.getAttribute(`${FREE} select[name="signal"]`, 'name'), 'signal');
  assert.equal(await page.inputValue(`${FREE} select[name="signal"]`), 'step');
  assert.equal(await page.inputValue(`${FREE} select[name="analysis"]`), 'step-fit');
  assert.equal(await page.inputValue(`${FREE} fieldset[data-signal="step"] input[name="final"]`), '7');
  await connectVirtual(page);
  // The device's description.
  assert.equal(await page.isVisible('.lb-bench-about'), true);
  assert.equal(await page.getAttribute('.lb-bench-about dl', 'data-cpr'), '979.62');
  assert.match(await page.textContent('.lb-bench-about'), /virtual bench/);
  assert.match(await page.textContent('.lb-bench-about'), /979\.62 counts per revolution/);
  // Connected but disarmed: nothing runs.
  assert.equal(await page.getAttribute('.lb-bench-armed', 'data-armed'), 'false');
  assert.equal(await page.isDisabled(`${FREE} .lb-experiment-run`), true);
  await arm(page);
  await page.click(`${FREE} .lb-experiment-run`);
  await page.waitForSelector(`${FREE} .lb-experiment-status[data-state="running"]`);
  // The recording is drawn while the run goes on, as on a scope.
  await page.waitForFunction(
    (sel) => Number(document.querySelector(`${sel} .lb-chart`).dataset.draws || 0) > 0
      && document.querySelector(`${sel} .lb-experiment-status`).dataset.state === 'running',
    FREE,
  );
  await page.waitForSelector(`${FREE} .lb-experiment-status[data-state="done"]`, { timeout: 30000 });
  const k = await measured(page, 'K_bench');
  const tau = await measured(page, 'tau_bench');
  t.diagnostic(`virtual bench: K = ${k} rad/s/V, τ = ${tau} s`);
  assert.ok(Math.abs(k - K) < 0.1 * K, `K = ${k}`);
  assert.ok(Math.abs(tau - TAU) < 0.1 * TAU, `τ = ${tau}`);
  // The fit's third output has no name in the block: it is reported, not kept.
  assert.match(await page.textContent(`${FREE} .lb-experiment-status`), /y0 = /);
  const draws = Number((await page.getAttribute(`${FREE} .lb-chart`, 'data-draws')) || 0);
  assert.ok(draws > 0, 'the recording is drawn');
  const csv = await download(page, () => page.click(`${FREE} [data-format="csv"]`));
  assert.equal(csv.name, 'bench-free.csv');
  const rows = csvRows(csv.bytes, 4 * 200 - 10);
  const setpoints = new Set(rows.map((r) => Number(r[4])));
  assert.ok(setpoints.has(0) && setpoints.has(7), `setpoints ${[...setpoints]}`);
  const tail = rows.slice(-100).map((r) => Number(r[3])).filter(Number.isFinite);
  const mean = tail.reduce((a, b) => a + b, 0) / tail.length;
  // Steady state: K·(7 V − 0.28 V of Coulomb friction), with 8-bit PWM (7.012 V).
  assert.ok(Math.abs(mean - K * (7.012 - 0.28)) < 0.5, `steady velocity ${mean}`);
  const json = JSON.parse((await download(page, () => page.click(`${FREE} [data-format="json"]`))).bytes.toString('utf8'));
  assert.equal(json.format, 'loopbook-recording');
  assert.equal(json.columns.t_s.length, rows.length);
  // The heartbeat worker kept the session alive through the whole run.
  assert.equal(await page.getAttribute('.lb-bench-armed', 'data-armed'), 'true');
  assert.equal(await page.getAttribute('.lb-bench-counters', 'data-watchdog'), '0');
  await page.click('.lb-bench-disarm');
  await page.waitForSelector('.lb-bench-armed[data-armed="false"]');
  assert.match(await page.textContent('.lb-bench-message'), /Disarmed\./);
  assert.deepEqual(problems, []);
  await page.close();
});

test('virtual bench: the form runs at 1 kHz, and refuses what it cannot run', async (t) => {
  const { page, problems } = await openBench(t);
  await connectVirtual(page);
  assert.equal(await page.getAttribute('.lb-bench-device', 'data-rate'), '200');
  // Disarmed, the chosen rate applies at once.
  await page.selectOption(`${FREE} select[name="sample-rate"]`, '1000');
  await page.waitForSelector('.lb-bench-device[data-rate="1000"]');
  await arm(page);
  // A fit of a sine is refused in words, before anything moves.
  await page.selectOption(`${FREE} select[name="signal"]`, 'sine');
  assert.equal(await page.isVisible(`${FREE} fieldset[data-signal="sine"]`), true);
  assert.equal(await page.isVisible(`${FREE} fieldset[data-signal="step"]`), false);
  await page.click(`${FREE} .lb-experiment-run`);
  await page.waitForSelector(`${FREE} .lb-experiment-status[data-state="refused"]`);
  assert.match(await page.textContent(`${FREE} .lb-experiment-status`), /needs a step signal/);
  await page.selectOption(`${FREE} select[name="signal"]`, 'step');
  await page.fill(`${FREE} fieldset[data-common] input[name="duration"]`, 'two');
  await page.click(`${FREE} .lb-experiment-run`);
  await page.waitForSelector(`${FREE} .lb-experiment-status[data-state="refused"]`);
  assert.match(await page.textContent(`${FREE} .lb-experiment-status`), /duration|two/);
  await page.fill(`${FREE} fieldset[data-common] input[name="duration"]`, '2.5');
  const before = await samplesSoFar(page);
  await runFree(page);
  const n = Number(await page.getAttribute(`${FREE} .lb-experiment-status`, 'data-samples'));
  t.diagnostic(`1 kHz: ${n} samples in 2.5 s; ${(await samplesSoFar(page)) - before} received`);
  assert.ok(n >= 2400 && n <= 2600, `${n} samples in 2.5 s at 1 kHz`);
  const k = await measured(page, 'K_bench');
  const tau = await measured(page, 'tau_bench');
  t.diagnostic(`1 kHz: K = ${k}, τ = ${tau}`);
  assert.ok(Math.abs(k - K) < 0.1 * K, `K = ${k}`);
  assert.ok(Math.abs(tau - TAU) < 0.1 * TAU, `τ = ${tau}`);
  // Armed, the rate stays and the run says why.
  await page.selectOption(`${FREE} select[name="sample-rate"]`, '200');
  await page.click(`${FREE} .lb-experiment-run`);
  await page.waitForSelector(`${FREE} .lb-experiment-status[data-state="refused"]`);
  assert.match(await page.textContent(`${FREE} .lb-experiment-status`), /only while disarmed/);
  assert.equal(await page.getAttribute('.lb-bench-counters', 'data-watchdog'), '0');
  assert.deepEqual(problems, []);
  await page.close();
});

test('virtual bench: a slow ramp from rest breaks the shaft loose near the dead zone', async (t) => {
  const { page, problems } = await openBench(t);
  await connectVirtual(page);
  await arm(page);
  await page.selectOption(`${FREE} select[name="signal"]`, 'ramp');
  await page.selectOption(`${FREE} select[name="analysis"]`, 'breakaway');
  // From 0 V at t = 0 and 0.2 V/s to 1.5 V, recorded for 3.5 s.
  const ramp = `${FREE} fieldset[data-signal="ramp"]`;
  await page.fill(`${ramp} input[name="at"]`, '0');
  await page.fill(`${ramp} input[name="rate"]`, '0.2');
  await page.fill(`${FREE} fieldset[data-common] input[name="duration"]`, '3.5');
  await runFree(page);
  const status = await page.textContent(`${FREE} .lb-experiment-status`);
  const u = Number(/u_breakaway = (-?[0-9]+(?:\.[0-9]+)?)/.exec(status)?.[1]);
  t.diagnostic(`breakaway at ${u} V`);
  assert.ok(Math.abs(u - STICTION) <= RIPPLE + 0.05, `breakaway ${u} V, stiction ${STICTION} ± ${RIPPLE} V`);
  const rows = csvRows((await download(page, () => page.click(`${FREE} [data-format="csv"]`))).bytes, 600);
  // The reference rises at the rate; the shaft stays at rest below the Coulomb friction
  // (0.28 V) and turns above the stiction with its ripple (0.32 + 0.04 V, plus a PWM step).
  const ref = rows.map((r) => Number(r[4]));
  assert.ok(ref.every((v, i) => i === 0 || v >= ref[i - 1]), 'the ramp only rises');
  // The encoder count shows it (at these speeds most 5 ms intervals see no count at all).
  const still = rows.filter((r) => Number(r[4]) < 0.27).map((r) => Number(r[2]));
  const moving = rows.filter((r) => Number(r[4]) > 0.45).map((r) => Number(r[2]));
  assert.ok(still.length > 100 && still.every((c) => c === still[0]), 'at rest below 0.27 V');
  assert.ok(moving.length > 50, `${moving.length} samples above 0.45 V`);
  assert.ok(moving[moving.length - 1] - moving[0] > 10, `counts ${moving[0]} → ${moving[moving.length - 1]}`);
  assert.deepEqual(problems, []);
  await page.close();
});

test('virtual bench: the form runs a chirp and the position loop', async (t) => {
  const { page, problems } = await openBench(t);
  await connectVirtual(page);
  await arm(page);
  // The position loop shows Kd with Kp and Ki, in the position loop's units.
  await page.selectOption(`${FREE} select[name="loop"]`, 'position');
  assert.equal(await page.isVisible(`${FREE} fieldset[data-loops="position"] input[name="kd"]`), true);
  assert.equal(await page.isVisible(`${FREE} input[name="kp"]`), true);
  assert.equal(await page.textContent(`${FREE} [data-gain="kp"]`), 'V/rad');
  assert.equal(await page.textContent(`${FREE} fieldset[data-signal="step"] [data-unit="signal"]`), 'rad');
  // A step to 3 rad with Kp = 3, Kd = 0.1 and the dead zone fed forward.
  const step = `${FREE} fieldset[data-signal="step"]`;
  await page.fill(`${step} input[name="initial"]`, '0');
  await page.fill(`${step} input[name="final"]`, '3');
  await page.fill(`${step} input[name="at"]`, '0.5');
  await page.fill(`${FREE} input[name="kp"]`, '3');
  await page.fill(`${FREE} input[name="kd"]`, '0.1');
  await page.fill(`${FREE} input[name="ff-pos"]`, '0.3');
  await page.fill(`${FREE} input[name="ff-neg"]`, '0.3');
  await page.fill(`${FREE} fieldset[data-common] input[name="duration"]`, '3');
  await page.selectOption(`${FREE} select[name="analysis"]`, 'step-info');
  await runFree(page);
  const status = await page.textContent(`${FREE} .lb-experiment-status`);
  t.diagnostic(`position step: ${status}`);
  assert.match(status, /t_peak = [0-9.]+/);
  // The CSV's count column: the shaft turned about 3 rad (979.62 counts a turn).
  let rows = csvRows((await download(page, () => page.click(`${FREE} [data-format="csv"]`))).bytes, 500);
  const turned = ((Number(rows[rows.length - 1][2]) - Number(rows[0][2])) * 2 * Math.PI) / 979.62;
  t.diagnostic(`position step: turned ${turned} rad`);
  assert.ok(Math.abs(turned - 3) < 0.1, `turned ${turned} rad`);

  // A chirp of 7 V from 2 to 40 rad/s over 6 s, a second of rest after it, fitted K/(τs + 1).
  await page.selectOption(`${FREE} select[name="loop"]`, 'open');
  assert.equal(await page.isVisible(`${FREE} input[name="kd"]`), false);
  await page.selectOption(`${FREE} select[name="signal"]`, 'chirp');
  await page.selectOption(`${FREE} select[name="analysis"]`, 'chirp');
  const chirp = `${FREE} fieldset[data-signal="chirp"]`;
  assert.equal(await page.isVisible(chirp), true);
  await page.fill(`${chirp} input[name="amplitude"]`, '7');
  await page.fill(`${chirp} input[name="omega"]`, '2');
  await page.fill(`${chirp} input[name="omega-end"]`, '40');
  await page.fill(`${chirp} input[name="chirp-time"]`, '8');
  await page.fill(`${FREE} fieldset[data-common] input[name="duration"]`, '7');
  await page.click(`${FREE} .lb-experiment-run`);
  await page.waitForSelector(`${FREE} .lb-experiment-status[data-state="refused"]`);
  assert.match(await page.textContent(`${FREE} .lb-experiment-status`), /cannot be longer than the run/);
  await page.fill(`${chirp} input[name="chirp-time"]`, '6');
  await runFree(page);
  const k = await measured(page, 'K_bench');
  const tau = await measured(page, 'tau_bench');
  const points = await page.$$eval(`${FREE} .lb-sweep-rows tbody tr`, (trs) =>
    trs.map((tr) => [Number(tr.dataset.w), Number(tr.dataset.gainDb), Number(tr.dataset.phaseDeg)]));
  t.diagnostic(`chirp: K = ${k}, τ = ${tau}, ${points.length} points`);
  assert.ok(points.length >= 8, `${points.length} points`);
  assert.ok(points.every(([w]) => w >= 2 && w <= 40), 'every point lies inside the band');
  assert.ok(Math.abs(k - K) < 0.1 * K, `K = ${k}`);
  assert.ok(Math.abs(tau - TAU) < 0.1 * TAU, `τ = ${tau}`);
  // Each point near the model through the 0.05 s velocity filter.
  for (const [w, db, ph] of points) {
    const mag = K / Math.hypot(1, w * TAU) / Math.hypot(1, w * 0.05);
    const phase = -(Math.atan(w * TAU) + Math.atan(w * 0.05)) * 180 / Math.PI;
    assert.ok(Math.abs(db - 20 * Math.log10(mag)) < 1, `${w} rad/s: ${db} dB`);
    assert.ok(Math.abs(ph - phase) < 8, `${w} rad/s: ${ph}°`);
  }
  assert.ok((await page.locator(`${FREE} .lb-experiment-bode canvas`).count()) >= 2);
  rows = csvRows((await download(page, () => page.click(`${FREE} [data-format="csv"]`))).bytes, 1000);
  assert.ok(rows.length > 1000);
  assert.deepEqual(problems, []);
  await page.close();
});

// ---------------------------------------------------------------------------------------------
// A fake Web Serial port. This function runs inside the page (page.addInitScript), so it is
// self-contained (with `{ granted: true }`, the browser already allows the page one port): a small device speaking docs/protocol.md (COBS, CRC-16/CCITT-FALSE,
// little-endian layouts) over a first-order motor, plus controls for the test.

function installFakeSerial(options = {}) {
  const crc16 = (bytes) => {
    let crc = 0xffff;
    for (const b of bytes) {
      crc ^= b << 8;
      for (let i = 0; i < 8; i++) crc = crc & 0x8000 ? ((crc << 1) ^ 0x1021) & 0xffff : (crc << 1) & 0xffff;
    }
    return crc;
  };
  const cobsEncode = (src) => {
    const out = [0];
    let at = 0;
    let code = 1;
    for (const b of src) {
      if (b === 0) {
        out[at] = code;
        at = out.length;
        out.push(0);
        code = 1;
      } else {
        out.push(b);
        code++;
        if (code === 0xff) {
          out[at] = code;
          at = out.length;
          out.push(0);
          code = 1;
        }
      }
    }
    out[at] = code;
    return out;
  };
  const cobsDecode = (src) => {
    const out = [];
    let i = 0;
    while (i < src.length) {
      const code = src[i++];
      if (code === 0) return null;
      for (let j = 1; j < code; j++) {
        if (i >= src.length) return null;
        out.push(src[i++]);
      }
      if (code < 0xff && i < src.length) out.push(0);
    }
    return out;
  };
  const frame = (type, seq, body, { badCrc = false } = {}) => {
    const decoded = [1, type, seq & 0xff, seq >> 8, ...body];
    const crc = crc16(decoded) ^ (badCrc ? 0x0001 : 0);
    decoded.push(crc & 0xff, crc >> 8);
    return [...cobsEncode(decoded), 0];
  };
  class Body {
    constructor() {
      this.bytes = [];
    }
    u8(v) {
      this.bytes.push(v & 0xff);
      return this;
    }
    u16(v) {
      this.bytes.push(v & 0xff, (v >> 8) & 0xff);
      return this;
    }
    u32(v) {
      const b = new Uint8Array(4);
      new DataView(b.buffer).setUint32(0, v >>> 0, true);
      this.bytes.push(...b);
      return this;
    }
    i32(v) {
      const b = new Uint8Array(4);
      new DataView(b.buffer).setInt32(0, v | 0, true);
      this.bytes.push(...b);
      return this;
    }
    f32(v) {
      const b = new Uint8Array(4);
      new DataView(b.buffer).setFloat32(0, v, true);
      this.bytes.push(...b);
      return this;
    }
  }
  const hello = (h) =>
    new Body()
      .u8(1).u8(h.board).u8(0).u8(1).u8(0).u8(12).u16(h.rates)
      .f32(979.62).f32(12).f32(12).f32(50).f32(500).f32(5).f32(40).f32(h.posRefMax)
      .u32(h.baud).u16(200).u16(500).bytes;
  const samples = (batchSeq, flags, list) => {
    const b = new Body().u16(batchSeq).u8(list.length).u8(flags);
    for (const s of list) b.u32(s.t_us).f32(s.v).i32(s.count).f32(s.w).f32(s.r);
    return b.bytes;
  };
  const status = (d) => {
    const b = new Body().u8(d.armed ? 1 : 0).u8(0).u8(d.armed ? 1 : 0).u8(d.disarmReason)
      .u32(d.armed ? d.nonce : 0).u32(Math.floor(d.t_us / 1000)).u16(200).u8(d.batch).u8(d.divider);
    for (const c of [0, 0, d.rxFrames, 0, 0, 0, 0, 0, 0, 0]) b.u32(c);
    return b.u16(0).u16(0).bytes;
  };
  const ack = (seq, type) => new Body().u16(seq).u8(type).bytes;

  const fake = {
    codec: { frame, hello, samples, crc16, cobsDecode },
    ports: [],
    received: [],
    opened: null,
    sent: 0,
    current: null,
    requested: 0,
  };

  function makePort() {
    const d = {
      seq: 0, batchSeq: 0, armed: false, nonce: 0, disarmReason: 0, divider: 0, batch: 2,
      mode: null, tick: 0, t_us: 0, w: 0, theta: 0, rxFrames: 0, timer: null, rx: [],
      controller: null, unplugged: false,
    };
    const push = (bytes) => {
      if (!d.unplugged && d.controller) d.controller.enqueue(new Uint8Array(bytes));
    };
    const send = (type, body, opts) => push(frame(type, d.seq++ & 0xffff, body, opts));
    const nextSample = () => {
      const ts = 0.005;
      let r = 0;
      if (d.armed && d.mode) {
        const t = d.tick * ts;
        const [p0, p1, p2] = d.mode.p;
        r = d.mode.signal === 1 ? (t < p2 ? p0 : p1) : d.mode.signal === 0 ? p0 : 0;
        d.tick++;
      }
      const v = d.armed ? r : 0;
      // Like the firmware: the tick reads the clock and the encoder, then drives the new
      // voltage until the next tick.
      const sample = { t_us: d.t_us, v, count: Math.floor((d.theta * 979.62) / (2 * Math.PI)), w: d.w, r };
      const wss = K_MODEL * v;
      const a = Math.exp(-ts / TAU_MODEL);
      d.theta += wss * ts + (d.w - wss) * TAU_MODEL * (1 - a);
      d.w = wss + (d.w - wss) * a;
      d.t_us += 5000;
      return sample;
    };
    const K_MODEL = 2.42;
    const TAU_MODEL = 0.0705;
    const stream = () => {
      if (d.unplugged || d.divider === 0) return;
      const list = [];
      for (let i = 0; i < d.batch; i++) list.push(nextSample());
      send(0x82, samples(d.batchSeq++ & 0xffff, d.armed ? 1 : 0, list));
      fake.sent += list.length;
      if (d.t_us % 250000 < 5000 * d.batch) send(0x83, status(d));
    };
    const onFrame = (bytes) => {
      const f = cobsDecode(bytes);
      if (!f || f.length < 6) return;
      const body = f.slice(4, f.length - 2);
      const crc = f[f.length - 2] | (f[f.length - 1] << 8);
      if (crc16(f.slice(0, f.length - 2)) !== crc) return;
      d.rxFrames++;
      const type = f[1];
      const seq = f[2] | (f[3] << 8);
      const view = new DataView(new Uint8Array(body).buffer);
      fake.received.push(type);
      switch (type) {
        case 0x01:
          send(0x81, hello({ board: 2, rates: 0x1f, baud: 115200, posRefMax: 100 }));
          break;
        case 0x02:
          if (!d.armed) {
            d.armed = true;
            d.nonce = view.getUint32(0, true);
            d.mode = null;
          }
          send(0x84, ack(seq, type));
          send(0x83, status(d));
          break;
        case 0x03:
          d.armed = false;
          d.disarmReason = 1;
          d.mode = null;
          send(0x83, status(d));
          send(0x84, ack(seq, type));
          break;
        case 0x06:
          d.mode = { signal: view.getUint8(1), p: [0, 1, 2, 3].map((i) => view.getFloat32(2 + 4 * i, true)) };
          d.tick = 0;
          send(0x84, ack(seq, type));
          break;
        case 0x08:
          d.batch = view.getUint8(2);
          d.divider = view.getUint8(3);
          send(0x84, ack(seq, type));
          break;
        case 0x0a:
          send(0x83, status(d));
          break;
        default:
          send(0x84, ack(seq, type));
      }
    };
    const port = {
      readable: null,
      writable: null,
      onconnect: null,
      ondisconnect: null,
      addEventListener() {},
      removeEventListener() {},
      getInfo: () => ({ usbVendorId: 0x2341, usbProductId: 0x0043 }),
      async open(options) {
        fake.opened = { baudRate: options.baudRate, bufferSize: options.bufferSize };
        port.readable = new ReadableStream({
          start(c) {
            d.controller = c;
          },
        });
        port.writable = new WritableStream({
          write(chunk) {
            if (d.unplugged) throw new DOMException('The device has been lost.', 'NetworkError');
            for (const b of chunk) {
              if (b === 0) {
                if (d.rx.length) onFrame(d.rx);
                d.rx = [];
              } else {
                d.rx.push(b);
              }
            }
          },
        });
        d.timer = setInterval(stream, 10);
      },
      async close() {
        clearInterval(d.timer);
      },
      async forget() {},
    };
    fake.current = {
      injectGarbage() {
        push([0x55, 0x13, 0x00, 0xde, 0xad, 0xbe, 0xef, 0x00]);
      },
      injectBadCrc() {
        const list = [nextSample(), nextSample()];
        send(0x82, samples(d.batchSeq++ & 0xffff, 1, list), { badCrc: true });
        fake.sent += list.length;
      },
      unplug() {
        d.unplugged = true;
        clearInterval(d.timer);
        d.controller.error(new DOMException('The device has been lost.', 'NetworkError'));
      },
      // The cable goes back in: the browser keeps the same port, closed, for the page to open.
      replug() {
        d.unplugged = false;
      },
    };
    fake.ports.push(port);
    return port;
  }

  const serial = {
    onconnect: null,
    ondisconnect: null,
    addEventListener() {},
    removeEventListener() {},
    async getPorts() {
      return fake.ports;
    },
    async requestPort() {
      fake.requested++;
      return makePort();
    },
  };
  // A port this origin was allowed on an earlier visit: getPorts() finds it at once.
  if (options.granted) makePort();
  Object.defineProperty(Navigator.prototype, 'serial', { get: () => serial, configurable: true });
  window.__fakeSerial = fake;
}

function golden(name) {
  const text = fs.readFileSync(path.join(import.meta.dirname, '..', 'vectors', 'protocol', 'frames.txt'), 'utf8');
  const line = text.split('\n').find((l) => l.startsWith(name + ' '));
  return line.split(' ')[1].trim();
}

test('fake serial port: garbage and a bad CRC are counted, a pulled cable keeps the recording', async (t) => {
  const { page, problems } = await openBench(t, installFakeSerial);

  // The fake's encoder is byte-exact with the Rust encoder's golden frames.
  const hex = (bytes) => bytes.map((b) => b.toString(16).padStart(2, '0')).join('');
  const fromPage = await page.evaluate(() => {
    const c = window.__fakeSerial.codec;
    return {
      // The sequence numbers are the frames' places in tests/vectors/protocol/frames.txt.
      hello: c.frame(0x81, 18, c.hello({ board: 2, rates: 0x1f, baud: 115200, posRefMax: 1000 })),
      samples: c.frame(0x82, 19, c.samples(0, 1, [{ t_us: 1000000, v: 7, count: -40, w: 23.7, r: 7 }])),
    };
  });
  assert.equal(hex(fromPage.hello), golden('evt_hello_uno'));
  assert.equal(hex(fromPage.samples), golden('evt_samples_1'));

  // Web Serial is present: the bar offers the Arduino, never at 1200 baud, and no port was
  // allowed before, so it asks for one.
  assert.equal(await page.isVisible('.lb-bench-noserial'), false);
  assert.equal(await page.isVisible('[data-bench-connect="serial"][data-choose]'), false);
  const bauds = await page.$$eval('select[data-bench-baud] option', (os) => os.map((o) => Number(o.value)));
  assert.ok(bauds.includes(115200) && !bauds.includes(1200), `${bauds}`);
  await page.selectOption('select[data-bench-baud]', '115200');
  await page.click('[data-bench-connect="serial"]:not([data-choose])');
  await page.waitForSelector('.lb-bench-state[data-state="ready"]');
  assert.equal(await page.evaluate(() => window.__fakeSerial.requested), 1);
  const opened = await page.evaluate(() => window.__fakeSerial.opened);
  assert.deepEqual(opened, { baudRate: 115200, bufferSize: 65536 });
  assert.match(await page.textContent('.lb-bench-about'), /Uno/);
  assert.equal(await page.isDisabled('select[data-bench-baud]'), true, 'the baud rate is fixed while connected');
  // The fake announces firmware 0.1.0: the bar offers the one the book ships (dist/firmware/).
  const shipped = JSON.parse(fs.readFileSync(path.join(DIST, 'firmware', 'firmware.json'), 'utf8')).version;
  await page.waitForSelector('.lb-flash[data-offer="update"]');
  assert.equal(await page.textContent('.lb-flash-line'), `The board runs firmware 0.1.0; the book has ${shipped}. Update it to use every experiment.`);
  assert.equal(await page.textContent('.lb-flash-open'), 'Update firmware…');

  await arm(page);
  const start = await samplesSoFar(page);
  await page.click(`${FREE} .lb-experiment-run`);
  await page.waitForSelector(`${FREE} .lb-experiment-status[data-state="running"]`);
  await waitForSamples(page, start + 200);
  await page.evaluate(() => {
    window.__fakeSerial.current.injectGarbage();
    window.__fakeSerial.current.injectBadCrc();
  });
  await waitForSamples(page, start + 560);
  // The counters show the damage (after their next 100 ms refresh).
  await page.waitForFunction(() => document.querySelector('.lb-bench-counters').dataset.crc === '1');
  const counters = await page.$eval('.lb-bench-counters', (e) => ({ ...e.dataset, text: e.textContent }));
  assert.equal(counters.crc, '1', counters.text);
  assert.equal(counters.framing, '2', counters.text);
  assert.equal(counters.gaps, '1', counters.text);
  assert.equal(counters.lostFrames, '1', counters.text);
  assert.equal(counters.lostBatches, '1', counters.text);
  assert.match(counters.text, /CRC errors 1/);

  // The cable is pulled in the middle of the run.
  await page.evaluate(() => window.__fakeSerial.current.unplug());
  await page.waitForSelector('.lb-bench-state[data-state="lost"]');
  await page.waitForSelector(`${FREE} .lb-experiment-status[data-state="interrupted"]`);
  const kept = Number(await page.getAttribute(`${FREE} .lb-experiment-status`, 'data-samples'));
  assert.ok(kept >= 540, `${kept} samples kept`);
  const log = await page.textContent('.lb-bench-message');
  assert.match(log, /connection to the bench was lost/);
  assert.match(log, new RegExp(`its ${kept} samples are kept`));
  assert.match(await page.textContent(`${FREE} .lb-experiment-status`), /NetworkError/);
  assert.equal(await page.getAttribute('.lb-bench-armed', 'data-armed'), 'false');
  // Every sample the page received during the run is in the export: the fake sent `sent`, of
  // which two were in the corrupt frame and some came before the run started.
  const sent = await page.evaluate(() => window.__fakeSerial.sent);
  assert.ok(kept <= sent - 2, `${kept} kept of ${sent} sent`);
  const csv = await download(page, () => page.click(`${FREE} [data-format="csv"]`));
  const text = csv.bytes.toString('utf8');
  assert.match(text, /\n# notes: interrupted \(NetworkError/);
  const rows = csvRows(csv.bytes, kept);
  assert.equal(rows.length, kept);
  t.diagnostic(`fake port: ${kept} samples kept of ${sent} sent; ${counters.text}`);

  // Plugged back in, reconnecting takes the same port without the chooser and never re-arms.
  await page.evaluate(() => window.__fakeSerial.current.replug());
  const armsBefore = await page.evaluate(() => window.__fakeSerial.received.filter((t) => t === 0x02).length);
  await page.click('[data-bench-connect="serial"]:not([data-choose])');
  await page.waitForSelector('.lb-bench-state[data-state="ready"]');
  await page.waitForTimeout(600);
  assert.equal(await page.evaluate(() => window.__fakeSerial.requested), 1, 'no second chooser');
  const armsAfter = await page.evaluate(() => window.__fakeSerial.received.filter((t) => t === 0x02).length);
  assert.equal(armsAfter, armsBefore);
  assert.equal(await page.getAttribute('.lb-bench-armed', 'data-armed'), 'false');
  assert.equal(await page.getAttribute(`${FREE} .lb-experiment-status`, 'data-samples'), String(kept), 'the old recording is still there');
  assert.equal(await page.isVisible(`${FREE} .lb-experiment-exports`), true);
  await page.click('.lb-bench-disconnect');
  await page.waitForSelector('.lb-bench-state[data-state="idle"]');
  assert.deepEqual(problems, []);
  await page.close();
});

test('a port allowed before is offered again without the chooser, and one tab at a time has it', async (t) => {
  const a = await openBench(t, installFakeSerial, { granted: true });
  const b = await openBench(t, installFakeSerial, { granted: true });
  for (const { page } of [a, b]) {
    const connect = '[data-bench-connect="serial"]:not([data-choose])';
    await page.waitForSelector(`${connect}[data-known="true"]`);
    assert.equal(await page.textContent(connect), 'Reconnect the Arduino');
    assert.equal(await page.isVisible('[data-bench-connect="serial"][data-choose]'), true);
  }
  await a.page.click('[data-bench-connect="serial"]:not([data-choose])');
  await a.page.waitForSelector('.lb-bench-state[data-state="ready"]');
  assert.equal(await a.page.evaluate(() => window.__fakeSerial.requested), 0, 'no chooser');
  // The second tab is told, and does not open the port.
  await b.page.click('[data-bench-connect="serial"]:not([data-choose])');
  await b.page.waitForFunction(() => /connected in another tab/.test(document.querySelector('.lb-bench-message')?.textContent || ''));
  assert.equal(await b.page.evaluate(() => window.__fakeSerial.opened), null);
  assert.equal(await b.page.getAttribute('.lb-bench-state', 'data-state'), 'idle');
  assert.equal(await b.page.isDisabled('[data-bench-connect="serial"]:not([data-choose])'), false);
  // The virtual bench is still there for it.
  assert.equal(await b.page.isDisabled('[data-bench-connect="virtual"]'), false);
  // Once the first tab lets go, the second connects.
  await a.page.click('.lb-bench-disconnect');
  await a.page.waitForSelector('.lb-bench-state[data-state="idle"]');
  await b.page.click('[data-bench-connect="serial"]:not([data-choose])');
  await b.page.waitForSelector('.lb-bench-state[data-state="ready"]');
  assert.equal(await b.page.evaluate(() => window.__fakeSerial.requested), 0);
  // A reload keeps the permission: the port is offered again at once.
  await a.page.reload();
  await a.page.waitForSelector('[data-bench-connect="serial"][data-known="true"]');
  assert.deepEqual(a.problems, []);
  assert.deepEqual(b.problems, []);
  await a.page.close();
  await b.page.close();
});

test('without Web Serial the bar says why and still offers the virtual bench', async (t) => {
  const { page, problems } = await openBench(t, () => {
    Object.defineProperty(Navigator.prototype, 'serial', { get: () => undefined, configurable: true });
  });
  assert.equal(await page.isVisible('.lb-bench-noserial'), true);
  assert.match(await page.textContent('.lb-bench-noserial'), /Chromium-based browser/);
  assert.equal(await page.isDisabled('[data-bench-connect="serial"]:not([data-choose])'), true);
  assert.equal(await page.isDisabled('[data-bench-connect="virtual"]'), false);
  await connectVirtual(page);
  await page.click('.lb-bench-disconnect');
  await page.waitForSelector('.lb-bench-state[data-state="idle"]');
  assert.equal(await page.isDisabled('[data-bench-connect="serial"]:not([data-choose])'), true, 'still unavailable');
  assert.deepEqual(problems, []);
  await page.close();
});
