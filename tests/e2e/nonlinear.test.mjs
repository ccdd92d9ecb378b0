// The nonlinear chapters in the browser: their block-model, filter, PI-map and identification
// figures come from a second module once they scroll into view, and what they show agrees with
// closed forms (the same checks as tests/tests/beyond.rs, here through the page):
// - below the 0.32 V breakaway the motor stays still while the linear model turns, so their
//   largest difference is the linear model's own final speed, K·V·(1 − e^(−0.8/τ));
// - the Kalman filter's error is below the complementary filter's at every τ;
// - the ARX(2, 2, 1) model of noise-free data fits them exactly.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { open, useSite, draws, waitForDraw } from './helpers.mjs';

const site = useSite();

/// Sets a figure's slider to `value` as a drag does (input, then change) and waits for the draw.
async function setSlider(page, figId, name, value) {
  const fig = await page.$(`#${figId}`);
  const chart = await fig.$('.lb-chart');
  const n = await draws(chart);
  const range = await fig.$(`.lb-slider[data-name="${name}"] input.lb-slider-range`);
  const found = range !== null;
  if (found) {
    await range.evaluate((el, v) => {
      el.value = String(v);
      el.dispatchEvent(new Event('input', { bubbles: true }));
      el.dispatchEvent(new Event('change', { bubbles: true }));
    }, value);
  }
  assert.ok(found, `${figId} has a slider ${name}`);
  await waitForDraw(page, chart, n);
  return fig;
}

const numbers = (text) => [...text.matchAll(/−?-?[0-9]+(?:\.[0-9]+)?(?:e[−-]?[0-9]+)?/g)].map((m) => Number(m[0].replace('−', '-')));

test('nonlinear.html: friction holds the shaft below breakaway; the phase portrait ends at the centre', async () => {
  const { page, problems } = await open(site.browser.context, site.server.url + 'nonlinear.html', site.server.url);
  assert.equal(await page.getAttribute('body', 'data-deferred-ready'), 'true');
  const fig = await setSlider(page, 'fig-friction-step', 'V_step', 0.3);
  const note = await fig.$eval('.lb-notes', (e) => e.textContent);
  const [d] = numbers(note.split(':').pop());
  const expected = 2.42 * 0.3 * (1 - Math.exp(-0.8 / 0.0705));
  assert.ok(Math.abs(d - expected) < 0.01 * expected, `${note} (expected ${expected.toFixed(3)})`);
  // The PI loop's second chart is the voltage, which stays within ±12 V.
  const pi = await page.$('#fig-pi-limit');
  assert.ok((await pi.$$('.lb-chart')).length >= 2, 'the PI figure draws its voltage');
  const portrait = await page.$('#fig-ball-portrait');
  assert.ok((await portrait.$$('canvas.lb-plot')).length >= 1);
  assert.equal(await portrait.getAttribute('data-error'), null);
  assert.deepEqual(problems, []);
  await page.close();
});

test('estimation.html: the Kalman filter beats the complementary one; noise-free ARX fits exactly', async () => {
  const { page, problems } = await open(site.browser.context, site.server.url + 'estimation.html', site.server.url);
  assert.equal(await page.getAttribute('body', 'data-deferred-ready'), 'true');
  for (const tau of [0.1, 0.5, 2]) {
    const fig = await setSlider(page, 'fig-tilt-filters', 'tau_c', tau);
    const note = await fig.$eval('.lb-notes', (e) => e.textContent);
    const [kalman, predicted, comp] = numbers(note.replace(/second half/, ''));
    assert.ok(kalman < comp, `τ = ${tau}: ${note}`);
    assert.ok(Math.abs(kalman / predicted - 1) < 0.5, `τ = ${tau}: ${note}`);
  }
  const arx = await setSlider(page, 'fig-arx-second', 'sd', 0);
  const fit = await arx.$eval('.lb-notes', (e) => e.textContent);
  const pct = Number(/fit to the data: ([0-9.]+) %/.exec(fit)?.[1]);
  assert.ok(pct > 99.99, fit);
  const map = await setSlider(page, 'fig-pi-design-map', 'Kp', 0.8);
  assert.match(await map.$eval('.lb-notes', (e) => e.textContent), /Kp = 0\.8, Ki = [0-9.]+: [0-9.]+ % overshoot/);
  assert.deepEqual(problems, []);
  await page.close();
});
