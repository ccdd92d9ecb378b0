// The lab bench page (bench.html): (a) the virtual bench end to end, a 0 → 7 V step recorded,
// fitted and exported; (b) a fake Web Serial port that speaks the real protocol, with garbage,
// a frame with a bad CRC and then a pulled cable (read() rejects with NetworkError) in the
// middle of a recording: nothing received is lost and the page never throws.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { open, download, useSite } from './helpers.mjs';

// The HexaMotor rig's model (docs/platform-notes.md, "The HexaMotor bench"): the fitted K and τ must be within
// 10 % of these.
const K = 2.42;
const TAU = 0.0705;

const site = useSite();

async function openBench(page) {
  await page.goto(site.server.url + 'bench.html');
  await page.waitForSelector('main[data-bench="ready"]', { timeout: 30000 });
}

/// Waits until the recording holds at least `n` samples.
async function waitForSamples(page, n, timeout = 20000) {
  await page.waitForFunction(
    (n) => Number(document.getElementById('bench-rec-status').dataset.samples || 0) >= n,
    n,
    { timeout },
  );
}

function parseCsv(text) {
  const lines = text.trim().split('\n');
  const header = lines.shift();
  const rows = lines.map((l) => l.split(','));
  return { header, rows };
}

async function fitResult(page) {
  await page.click('#bench-fit');
  await page.waitForFunction(() => document.getElementById('bench-fit-result').dataset.k, null, { timeout: 10000 });
  const k = Number(await page.getAttribute('#bench-fit-result', 'data-k'));
  const tau = Number(await page.getAttribute('#bench-fit-result', 'data-tau'));
  return { k, tau };
}

function checkCsv(bytes, minRows) {
  const { header, rows } = parseCsv(bytes.toString('utf8'));
  assert.equal(header, 't_s,u_V,count,velocity_rad_s,setpoint');
  assert.ok(rows.length >= minRows, `${rows.length} rows`);
  let last = -Infinity;
  for (const r of rows) {
    assert.equal(r.length, 5, `row ${r}`);
    const t = Number(r[0]);
    assert.ok(t > last, `time goes forward (${t} after ${last})`);
    last = t;
    assert.ok(Number.isInteger(Number(r[2])), `count ${r[2]}`);
    assert.ok(r[3] === '' || Number.isFinite(Number(r[3])), `velocity ${r[3]}`);
  }
  return rows;
}

test('virtual bench: connect, arm, record a 0 → 7 V step, fit K and τ, export', async (t) => {
  const { page, problems } = await open(site.browser.context, site.server.url + 'bench.html', site.server.url);
  await page.waitForSelector('main[data-bench="ready"]');
  assert.equal(await page.isDisabled('#bench-arm'), true, 'nothing to arm before connecting');
  await page.click('#bench-connect-virtual');
  await page.waitForSelector('#bench-link[data-state="ready"]');
  // The device panel shows the DeviceHello.
  assert.equal(await page.isVisible('#bench-device'), true);
  assert.equal(await page.getAttribute('#bench-device', 'data-cpr'), '979.62');
  assert.match(await page.textContent('#bench-device'), /virtual bench/);
  assert.match(await page.textContent('#bench-device'), /979\.62 counts per revolution/);
  // Connected but disarmed: no experiment can start.
  assert.equal(await page.getAttribute('#bench-armed', 'data-armed'), 'false');
  assert.equal(await page.isDisabled('#bench-run'), true);
  await page.click('#bench-arm');
  await page.waitForSelector('#bench-armed[data-armed="true"]');
  await page.click('[data-preset="step07"]');
  await page.click('#bench-rec-start');
  await page.click('#bench-run');
  // 200 Hz: 3.2 s of samples covers the step at 1 s and more than 25 τ after it.
  await waitForSamples(page, 640);
  await page.click('#bench-rec-stop');
  await page.waitForSelector('#bench-rec-status[data-state="stopped"]');
  assert.match(await page.textContent('#bench-rec-status'), /step 0 → 7 V at 1 s/);
  const { k, tau } = await fitResult(page);
  t.diagnostic(`virtual bench: K = ${k} rad/s/V, τ = ${tau} s`);
  assert.ok(Math.abs(k - K) < 0.1 * K, `K = ${k}`);
  assert.ok(Math.abs(tau - TAU) < 0.1 * TAU, `τ = ${tau}`);
  // The scope and the fit chart drew.
  for (const id of ['#bench-scope-velocity', '#bench-scope-voltage', '#bench-fit-chart']) {
    const drawn = Number((await page.getAttribute(`${id} .lb-chart`, 'data-draws')) || 0);
    assert.ok(drawn > 0, `${id} drew`);
  }
  const csv = await download(page, () => page.click('#bench-export-csv'));
  assert.equal(csv.name, 'bench-recording.csv');
  const rows = checkCsv(csv.bytes, 640);
  const setpoints = new Set(rows.map((r) => Number(r[4])));
  assert.ok(setpoints.has(0) && setpoints.has(7), `setpoints ${[...setpoints]}`);
  const tail = rows.slice(-100).map((r) => Number(r[3])).filter(Number.isFinite);
  const mean = tail.reduce((a, b) => a + b, 0) / tail.length;
  // Steady state: K·(7 V − 0.28 V of Coulomb friction), with 8-bit PWM (7.012 V).
  assert.ok(Math.abs(mean - K * (7.012 - 0.28)) < 0.5, `steady velocity ${mean}`);
  const json = await download(page, () => page.click('#bench-export-json'));
  const doc = JSON.parse(json.bytes.toString('utf8'));
  assert.equal(doc.format, 'loopbook-bench-recording');
  assert.equal(doc.state, 'stopped');
  assert.equal(doc.samples, rows.length);
  assert.equal(doc.columns.t_s.length, rows.length);
  assert.ok(Math.abs(doc.fit.k - k) < 1e-9);
  // The heartbeat worker kept the session alive through the whole experiment.
  assert.equal(await page.getAttribute('#bench-armed', 'data-armed'), 'true');
  assert.equal(await page.getAttribute('#bench-status', 'data-watchdog'), '0');
  await page.click('#bench-disarm');
  await page.waitForSelector('#bench-armed[data-armed="false"]');
  assert.match(await page.textContent('#bench-messages'), /Disarmed\./);
  assert.deepEqual(problems, []);
  await page.close();
});

test('virtual bench: a slow ramp from rest breaks the shaft loose near the dead zone', async () => {
  const { page, problems } = await open(site.browser.context, site.server.url + 'bench.html', site.server.url);
  await page.waitForSelector('main[data-bench="ready"]');
  await page.click('#bench-connect-virtual');
  await page.waitForSelector('#bench-link[data-state="ready"]');
  await page.click('#bench-arm');
  await page.waitForSelector('#bench-armed[data-armed="true"]');
  await page.selectOption('#bench-signal', 'ramp');
  // The form's ramp: from 0 V at 0.2 V/s to 1.5 V.
  await page.fill('[data-signal="ramp"] input[name="rate"]', '0.2');
  await page.click('#bench-rec-start');
  await page.click('#bench-run');
  await waitForSamples(page, 600);
  await page.click('#bench-rec-stop');
  assert.match(await page.textContent('#bench-rec-status'), /ramp 0 → 1\.5 V at 0\.2 V\/s/);
  const csv = await download(page, () => page.click('#bench-export-csv'));
  const rows = checkCsv(csv.bytes, 600);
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

// ---------------------------------------------------------------------------------------------
// A fake Web Serial port. This function runs inside the page (page.addInitScript), so it is
// self-contained: a small device speaking docs/protocol.md (COBS, CRC-16/CCITT-FALSE,
// little-endian layouts) over a first-order motor, plus controls for the test.

function installFakeSerial() {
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
      return makePort();
    },
  };
  Object.defineProperty(Navigator.prototype, 'serial', { get: () => serial, configurable: true });
  window.__fakeSerial = fake;
}

function golden(name) {
  const text = fs.readFileSync(path.join(import.meta.dirname, '..', 'vectors', 'protocol', 'frames.txt'), 'utf8');
  const line = text.split('\n').find((l) => l.startsWith(name + ' '));
  return line.split(' ')[1].trim();
}

test('fake serial port: garbage and a bad CRC are counted, a pulled cable keeps the recording', async (t) => {
  const page = await site.browser.context.newPage();
  const problems = [];
  page.on('console', (msg) => {
    if (msg.type() === 'error') problems.push(`console.error: ${msg.text()}`);
  });
  page.on('pageerror', (err) => problems.push(`pageerror: ${err.message}`));
  page.on('console', (msg) => msg.type() === 'warning' && t.diagnostic(`console.warn: ${msg.text()}`));
  await page.addInitScript(installFakeSerial);
  await openBench(page);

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

  // Web Serial is present now: the page offers the Arduino, never at 1200 baud.
  assert.equal(await page.isVisible('#bench-serial-missing'), false);
  const bauds = await page.$$eval('#bench-baud option', (os) => os.map((o) => Number(o.value)));
  assert.ok(bauds.includes(115200) && !bauds.includes(1200), `${bauds}`);
  await page.selectOption('#bench-baud', '115200');
  await page.click('#bench-connect-serial');
  await page.waitForSelector('#bench-link[data-state="ready"]');
  const opened = await page.evaluate(() => window.__fakeSerial.opened);
  assert.deepEqual(opened, { baudRate: 115200, bufferSize: 65536 });
  assert.match(await page.textContent('#bench-device'), /Uno/);

  await page.click('#bench-arm');
  await page.waitForSelector('#bench-armed[data-armed="true"]');
  await page.click('[data-preset="step07"]');
  await page.click('#bench-rec-start');
  await page.click('#bench-run');
  await waitForSamples(page, 200);
  await page.evaluate(() => {
    window.__fakeSerial.current.injectGarbage();
    window.__fakeSerial.current.injectBadCrc();
  });
  await waitForSamples(page, 560);
  // The status line counted the damage (after its next 100 ms refresh).
  await page.waitForFunction(() => document.getElementById('bench-status').dataset.crc === '1');
  const status = await page.$eval('#bench-status', (e) => ({ ...e.dataset, text: e.textContent }));
  assert.equal(status.crc, '1', status.text);
  assert.equal(status.framing, '2', status.text);
  assert.equal(status.gaps, '1', status.text);
  assert.equal(status.lostFrames, '1', status.text);
  assert.equal(status.lostBatches, '1', status.text);
  assert.match(status.text, /CRC errors 1/);

  // The cable is pulled in the middle of the recording.
  await page.evaluate(() => window.__fakeSerial.current.unplug());
  await page.waitForSelector('#bench-link[data-state="lost"]');
  await page.waitForSelector('#bench-rec-status[data-state="interrupted"]');
  const kept = Number(await page.getAttribute('#bench-rec-status', 'data-samples'));
  assert.ok(kept >= 560, `${kept} samples kept`);
  assert.match(await page.textContent('#bench-messages'), /connection to the bench was lost/);
  assert.match(await page.textContent('#bench-messages'), new RegExp(`its ${kept} samples are kept`));
  assert.match(await page.textContent('#bench-rec-status'), /NetworkError/);
  assert.equal(await page.getAttribute('#bench-armed', 'data-armed'), 'false');
  // Every sample the page received is in the export: the fake sent `sent`, of which two were
  // in the corrupt frame and some came before the recording started.
  const sent = await page.evaluate(() => window.__fakeSerial.sent);
  assert.ok(kept <= sent - 2, `${kept} kept of ${sent} sent`);
  const csv = await download(page, () => page.click('#bench-export-csv'));
  const rows = checkCsv(csv.bytes, kept);
  assert.equal(rows.length, kept);
  const json = JSON.parse((await download(page, () => page.click('#bench-export-json'))).bytes.toString('utf8'));
  assert.equal(json.state, 'interrupted');
  assert.match(json.interruption, /NetworkError/);
  assert.equal(json.samples, kept);
  assert.equal(json.counters.crc_errors, 1);
  // The interrupted recording still holds the step (at 1 s of the mode): it can be fitted.
  const { k, tau } = await fitResult(page);
  t.diagnostic(`fake port: ${kept} samples kept of ${sent} sent; K = ${k}, τ = ${tau}; ${status.text}`);
  assert.ok(Math.abs(k - K) < 0.1 * K, `K = ${k}`);
  assert.ok(Math.abs(tau - TAU) < 0.1 * TAU, `τ = ${tau}`);

  // Reconnecting never re-arms: no Arm reaches the new port, and the page shows disarmed.
  const armsBefore = await page.evaluate(() => window.__fakeSerial.received.filter((t) => t === 0x02).length);
  await page.click('#bench-connect-serial');
  await page.waitForSelector('#bench-link[data-state="ready"]');
  await page.waitForTimeout(600);
  const armsAfter = await page.evaluate(() => window.__fakeSerial.received.filter((t) => t === 0x02).length);
  assert.equal(armsAfter, armsBefore);
  assert.equal(await page.getAttribute('#bench-armed', 'data-armed'), 'false');
  assert.equal(await page.getAttribute('#bench-rec-status', 'data-samples'), String(kept), 'the old recording is still there');
  await page.click('#bench-disconnect');
  await page.waitForSelector('#bench-link[data-state="idle"]');
  assert.deepEqual(problems, []);
  await page.close();
});

test('without Web Serial the page says why and still offers the virtual bench', async () => {
  const page = await site.browser.context.newPage();
  const problems = [];
  page.on('console', (msg) => msg.type() === 'error' && problems.push(msg.text()));
  page.on('pageerror', (err) => problems.push(err.message));
  await page.addInitScript(() => {
    Object.defineProperty(Navigator.prototype, 'serial', { get: () => undefined, configurable: true });
  });
  await openBench(page);
  assert.equal(await page.isVisible('#bench-serial-missing'), true);
  assert.match(await page.textContent('#bench-serial-missing'), /Chromium-based browser/);
  assert.equal(await page.isDisabled('#bench-connect-serial'), true);
  assert.equal(await page.isDisabled('#bench-connect-virtual'), false);
  assert.deepEqual(problems, []);
  await page.close();
});
