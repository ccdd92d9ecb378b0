// `cargo xtask bench-web`: slider-to-frame latency on a step and a Bode figure at 2 000 points
// and on the nonlinear chapters' figures (block models, filters, PI map, identification) in
// headless Chromium, and the gzip weight of each page's first load (and of what it loads later). A measurement, not a test:
// it prints the figures and fails only if the page does not work.
//
// Latency is measured by the page itself: each figure, after drawing the frame that follows an
// input event, dispatches `lb-frame` with `latency` (the last input event → end of that
// frame's drawing), `simulate` (the sim-core work in the input handler) and `draw`
// (decimation, plotting and painting of every chart of the figure). The slider is dragged with
// the mouse (real input events, which Chromium delivers at the start of a frame, as it does
// for a student's drag).
import zlib from 'node:zlib';
import { serve, launch, open, labPages, DIST } from './helpers.mjs';

const N = Number(process.env.BENCH_SAMPLES || 200);

function pct(xs, p) {
  const s = [...xs].sort((a, b) => a - b);
  return s[Math.min(s.length - 1, Math.max(0, Math.ceil((p / 100) * s.length) - 1))];
}

const fmt = (x) => x.toFixed(2).padStart(7);

async function sliderRun(page, figId) {
  const fig = await page.$(`#${figId}`);
  const range = await fig.$('input.lb-slider-range');
  await range.scrollIntoViewIfNeeded();
  await fig.evaluate((f) => {
    window.__lbFrames = [];
    f.addEventListener('lb-frame', (e) => window.__lbFrames.push(e.detail));
  });
  const box = await range.boundingBox();
  const y = box.y + box.height / 2;
  const x0 = box.x + 6;
  const x1 = box.x + box.width - 6;
  await page.mouse.move(x0, y);
  await page.mouse.down();
  // Back and forth across the track, one pixel-ish step per move, until N frames are drawn.
  let i = 0;
  while ((await page.evaluate(() => window.__lbFrames.length)) < N && i < 20 * N) {
    const u = (i % 200) / 200;
    const f = u < 0.5 ? 2 * u : 2 - 2 * u;
    await page.mouse.move(x0 + (x1 - x0) * f, y);
    i++;
  }
  await page.mouse.up();
  await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
  const samples = await page.evaluate(() => window.__lbFrames.slice());
  const charts = await fig.$$eval('.lb-chart', (cs) => cs.length);
  return { points: charts, samples: samples.slice(0, N) };
}

async function weight(browser, url, base) {
  const page = await browser.context.newPage();
  const bodies = [];
  page.on('response', async (res) => {
    try {
      bodies.push({ url: res.url().replace(base, ''), body: await res.body() });
    } catch {
      /* redirects have no body */
    }
  });
  await page.goto(url);
  await page.waitForSelector('body[data-ready="true"]');
  await page.evaluate(() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r))));
  await page.waitForLoadState('networkidle');
  const first = bodies.length;
  // What the page loads only when a deferred figure scrolls into view.
  const waiting = await page.$('figure.lb-figure[data-deferred="waiting"]');
  if (waiting) {
    await waiting.scrollIntoViewIfNeeded();
    await page.waitForSelector('body[data-deferred-ready="true"]');
    await page.waitForLoadState('networkidle');
  }
  await page.close();
  const measure = (b) => ({ url: b.url, raw: b.body.length, gzip: zlib.gzipSync(b.body, { level: 9 }).length });
  const rows = bodies.slice(0, first).map(measure);
  const deferred = bodies.slice(first).map(measure);
  return { rows, deferred, raw: rows.reduce((a, r) => a + r.raw, 0), gzip: rows.reduce((a, r) => a + r.gzip, 0) };
}


// The virtual bench streaming at 1 kHz for BENCH_STREAM_S seconds (default 600) on the bench
// page: a constant 6 V run with the recording drawn live (the last 10 s, every 250 ms) and every
// batch journalled to IndexedDB. Reported: samples expected, received, recorded and journalled,
// and the link's losses (0 is the goal); the main thread's frame interval (16.7 ms at 60 Hz means
// no frame was late) and its long tasks; the JS heap at the start, the middle and the end (flat
// apart from the recording, which lives in wasm memory and the journal).
async function stream(browser, base, seconds) {
  const page = await browser.context.newPage();
  const problems = [];
  page.on('pageerror', (err) => problems.push(err.message));
  await page.goto(base + 'bench.html');
  await page.waitForSelector('body[data-ready="true"]', { timeout: 30000 });
  const cdp = await page.context().newCDPSession(page);
  await cdp.send('Performance.enable');
  // The heap after a full collection: what the page holds, not garbage waiting for the GC.
  const heap = async () => {
    await cdp.send('HeapProfiler.collectGarbage');
    const { metrics } = await cdp.send('Performance.getMetrics');
    return metrics.find((m) => m.name === 'JSHeapUsedSize').value / 1e6;
  };
  const FREE = '#exp-free';
  await page.click('[data-bench-connect="virtual"]');
  await page.waitForSelector('.lb-bench-state[data-state="ready"]', { timeout: 20000 });
  await page.selectOption(`${FREE} select[name="sample-rate"]`, '1000');
  await page.waitForSelector('.lb-bench-device[data-rate="1000"]');
  await page.click('.lb-bench-arm');
  await page.waitForSelector('.lb-bench-armed[data-armed="true"]');
  await page.selectOption(`${FREE} select[name="signal"]`, 'constant');
  await page.fill(`${FREE} fieldset[data-signal="constant"] input[name="level"]`, '6');
  await page.selectOption(`${FREE} select[name="analysis"]`, 'none');
  await page.fill(`${FREE} fieldset[data-common] input[name="duration"]`, String(seconds));
  await page.evaluate(() => {
    window.__frames = [];
    window.__long = [];
    let last = performance.now();
    const tick = (t) => {
      window.__frames.push(t - last);
      last = t;
      if (!window.__stopFrames) requestAnimationFrame(tick);
    };
    requestAnimationFrame(tick);
    new PerformanceObserver((l) => {
      for (const e of l.getEntries()) window.__long.push([e.duration, e.startTime]);
    }).observe({ type: 'longtask', buffered: false });
    window.__t0 = performance.now();
  });
  const before = Number((await page.getAttribute('.lb-bench-counters', 'data-samples')) || 0);
  const heaps = [['start', await heap()]];
  await page.click(`${FREE} .lb-experiment-run`);
  await page.waitForSelector(`${FREE} .lb-experiment-status[data-state="running"]`);
  const t0 = Date.now();
  let middle = false;
  while (!(await page.$(`${FREE} .lb-experiment-status[data-state="done"]`))) {
    if ((Date.now() - t0) / 1000 > seconds + 120) throw new Error('the run did not end');
    if (!middle && (Date.now() - t0) / 1000 > seconds / 2) {
      heaps.push(['middle', await heap()]);
      middle = true;
    }
    await page.waitForTimeout(1000);
  }
  heaps.push(['end', await heap()]);
  const stats = await page.evaluate(() => {
    window.__stopFrames = true;
    return { frames: window.__frames.slice(2), long: window.__long.map(([d, t]) => [d, (t - window.__t0) / 1000]) };
  });
  const counter = async (name) => Number((await page.getAttribute('.lb-bench-counters', name)) || 0);
  const received = (await counter('data-samples')) - before;
  const recorded = Number(await page.getAttribute(`${FREE} .lb-experiment-status`, 'data-samples'));
  const lost = {
    gaps: await counter('data-gaps'),
    frames: await counter('data-lost-frames'),
    batches: await counter('data-lost-batches'),
    crc: await counter('data-crc'),
    framing: await counter('data-framing'),
  };
  // The journal: the samples of the newest run in IndexedDB.
  const journalled = await page.evaluate(
    () =>
      new Promise((resolve, reject) => {
        const r = indexedDB.open('loopbook-recordings');
        r.onerror = () => reject(r.error);
        r.onsuccess = () => {
          const db = r.result;
          const t = db.transaction(['runs', 'chunks'], 'readonly');
          const runs = t.objectStore('runs').getAll();
          runs.onsuccess = () => {
            const newest = runs.result.sort((a, b) => String(b.date).localeCompare(String(a.date)))[0];
            if (!newest) return resolve(0);
            const chunks = t.objectStore('chunks').index('key').getAll(newest.key);
            chunks.onsuccess = () => {
              // Each chunk is a Float64Array of 7 numbers per sample (www/recordings.js).
              resolve(chunks.result.reduce((n, c) => n + Math.floor(c.data.length / 7), 0));
            };
          };
        };
      }),
  );
  await page.close();
  const f = stats.frames;
  console.log(`\nvirtual bench at 1 kHz for ${seconds} s, recording drawn live and journalled to IndexedDB`);
  console.log(`  samples: expected ${seconds * 1000}, received ${received}, in the recording ${recorded}, journalled ${journalled}`);
  console.log(`  lost: ${lost.frames} frames in ${lost.gaps} gaps, ${lost.batches} batches; CRC ${lost.crc}, framing ${lost.framing} (goal 0)`);
  console.log(`  frame interval: p50 ${fmt(pct(f, 50))} p95 ${fmt(pct(f, 95))} max ${fmt(Math.max(...f))} ms over ${f.length} frames (16.7 = on time at 60 Hz; goal p95 ≤ 16.7)`);
  const long = stats.long;
  console.log(`  long tasks (> 50 ms): ${long.length}${long.length ? `: ${long.map(([d, t]) => `${d.toFixed(0)} ms at ${t.toFixed(1)} s`).join(', ')}` : ''}`);
  console.log(`  JS heap: ${heaps.map(([k, v]) => `${k} ${v.toFixed(1)} MB`).join(', ')}`);
  if (problems.length) console.log('  page errors:', problems);
  return problems.length === 0;
}

const server = await serve(DIST);
const browser = await launch();
let failed = false;
try {
  // The LTI figures of the HexaMotor chapter, then the block models (nonlinear, phase
  // portrait), the filters, the sampled-PI map and the identification of the later chapters.
  const runs = [
    ['hexamotor-velocity.html', ['step', 'bode']],
    ['nonlinear.html', ['friction', 'nonlinear', 'phase-portrait']],
    ['estimation.html', ['estimator', 'pi-map', 'identify']],
  ];
  const all = [];
  for (const [lab, kinds] of runs) {
    const { page, problems } = await open(browser.context, server.url + lab, server.url);
    const pick = async (kind) =>
      page.$$eval(`figure.lb-figure[data-kind="${kind}"]`, (fs) => fs.filter((f) => f.querySelector('input.lb-slider-range')).map((f) => f.id)[0]);
    console.log(`\nslider-to-frame latency on ${lab}, ${N} slider moves per figure`);
    console.log('figure                     charts   latency p50    p95 |  simulate p50   p95 |  draw p50    p95  (ms)');
    for (const kind of kinds) {
      const id = await pick(kind);
      if (!id) {
        console.log(`no ${kind} figure with a slider on ${lab}`);
        failed = true;
        continue;
      }
      const { points, samples } = await sliderRun(page, id);
      const l = samples.map((s) => s.latency);
      const sm = samples.map((s) => s.simulate);
      const d = samples.map((s) => s.draw);
      all.push(...samples);
      console.log(
        `${(kind + ' ' + id).padEnd(28)} ${String(points).padStart(3)}   ${fmt(pct(l, 50))} ${fmt(pct(l, 95))} | ${fmt(pct(sm, 50))} ${fmt(pct(sm, 95))} | ${fmt(pct(d, 50))} ${fmt(pct(d, 95))}`,
      );
    }
    if (problems.length) {
      console.log('page problems:', problems);
      failed = true;
    }
    await page.close();
  }
  const work = all.map((s) => s.simulate + s.draw);
  const lat = all.map((s) => s.latency);
  console.log(`all                               latency p50 ${fmt(pct(lat, 50))}  p95 ${fmt(pct(lat, 95))}   work (simulate + draw) p50 ${fmt(pct(work, 50))}  p95 ${fmt(pct(work, 95))}   goal p95 ≤ 16 ms`);

  // Every lab page (each loads its own lab module), then the contents page.
  const weighed = [...labPages().map((f) => ['lab page', f]), ['contents page', 'index.html']];
  for (const [name, file] of weighed) {
    const w = await weight(browser, server.url + file, server.url);
    // KB = 1000 bytes, as in the goal; KiB beside it.
    const kb = (n) => `${(n / 1000).toFixed(1)} KB (${(n / 1024).toFixed(1)} KiB)`;
    console.log(`\n${name} (${file}), cold cache: ${w.rows.length} requests, ${kb(w.raw)} raw, ${kb(w.gzip)} gzip (goal ≤ 300 KB gzip)`);
    for (const r of w.rows) console.log(`  ${r.url.padEnd(40)} ${String(r.raw).padStart(9)} B  ${String(r.gzip).padStart(8)} B gzip`);
    if (w.deferred.length) {
      const g = w.deferred.reduce((a, r) => a + r.gzip, 0);
      console.log(`  then, scrolled to its first deferred figure: ${kb(g)} gzip more`);
      for (const r of w.deferred) console.log(`  ${r.url.padEnd(40)} ${String(r.raw).padStart(9)} B  ${String(r.gzip).padStart(8)} B gzip`);
    }
  }
  // sim-core's lsim in the bench module against the same call natively (cargo xtask bench-web
  // runs crates/sim-core/examples/lsim_timing.rs first and passes its figure).
  const native = Number(process.env.LOOPBOOK_NATIVE_LSIM_NS || NaN);
  const { page: bp } = await open(browser.context, server.url + 'bench.html', server.url);
  // The bench page loads the bench module on connecting; here it is loaded directly.
  const wasmNs = await bp.evaluate(async () => {
    const m = await import('./pkg/loopbook_bench.js');
    await m.default();
    return m.bench_lsim_ns_per_sample(200000, 7);
  });
  await bp.close();
  const ratio = Number.isFinite(native) ? (wasmNs / native).toFixed(2) : 'n/a (run through cargo xtask bench-web)';
  console.log(`\nlsim, 200 000 samples, best of 7: wasm ${wasmNs.toFixed(1)} ns/sample, native ${Number.isFinite(native) ? native.toFixed(1) : '?'} ns/sample, ratio ${ratio} (goal ≤ 2)`);
  const seconds = Number(process.env.BENCH_STREAM_S || 600);
  if (seconds > 0 && !(await stream(browser, server.url, seconds))) failed = true;
} finally {
  await browser.close();
  await server.close();
}
process.exit(failed ? 1 : 0);
