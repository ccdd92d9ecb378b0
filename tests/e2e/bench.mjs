// `cargo xtask bench-web`: slider-to-frame latency on a step and a Bode figure at 2 000 points
// in headless Chromium, and the gzip weight of the first page. A measurement, not a test:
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
  await page.close();
  const rows = bodies.map((b) => ({ url: b.url, raw: b.body.length, gzip: zlib.gzipSync(b.body, { level: 9 }).length }));
  return { rows, raw: rows.reduce((a, r) => a + r.raw, 0), gzip: rows.reduce((a, r) => a + r.gzip, 0) };
}

const server = await serve(DIST);
const browser = await launch();
let failed = false;
try {
  const lab = labPages().find((f) => f.startsWith('hexamotor')) || labPages()[0];
  const { page, problems } = await open(browser.context, server.url + lab, server.url);
  const pick = async (kind) =>
    page.$$eval(`figure.lb-figure[data-kind="${kind}"]`, (fs) => fs.filter((f) => f.querySelector('input.lb-slider-range')).map((f) => f.id)[0]);
  const targets = [['step', await pick('step')], ['bode', await pick('bode')]];
  console.log(`slider-to-frame latency on ${lab}, ${N} slider moves per figure, 2 000 samples per response`);
  console.log('figure                     charts   latency p50    p95 |  simulate p50   p95 |  draw p50    p95  (ms)');
  const all = [];
  for (const [kind, id] of targets) {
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
  const work = all.map((s) => s.simulate + s.draw);
  const lat = all.map((s) => s.latency);
  console.log(`all                               latency p50 ${fmt(pct(lat, 50))}  p95 ${fmt(pct(lat, 95))}   work (simulate + draw) p50 ${fmt(pct(work, 50))}  p95 ${fmt(pct(work, 95))}   goal p95 ≤ 16 ms`);
  if (problems.length) {
    console.log('page problems:', problems);
    failed = true;
  }
  await page.close();

  // Every lab page (each loads its own lab module), then the contents page.
  const weighed = [...labPages().map((f) => ['lab page', f]), ['contents page', 'index.html']];
  for (const [name, file] of weighed) {
    const w = await weight(browser, server.url + file, server.url);
    // KB = 1000 bytes, as in the goal; KiB beside it.
    const kb = (n) => `${(n / 1000).toFixed(1)} KB (${(n / 1024).toFixed(1)} KiB)`;
    console.log(`\n${name} (${file}), cold cache: ${w.rows.length} requests, ${kb(w.raw)} raw, ${kb(w.gzip)} gzip (goal ≤ 300 KB gzip)`);
    for (const r of w.rows) console.log(`  ${r.url.padEnd(40)} ${String(r.raw).padStart(9)} B  ${String(r.gzip).padStart(8)} B gzip`);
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
} finally {
  await browser.close();
  await server.close();
}
process.exit(failed ? 1 : 0);
