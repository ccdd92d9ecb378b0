// For every exercise of every lab: a right and a wrong answer get the right feedback (a wrong
// one shows the hint), an attempt offers the worked solution, and progress survives a reload.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { open, labPages, evaluate, values, useSite } from './helpers.mjs';

const site = useSite();

async function answer(ex, name, text) {
  const box = await ex.$(`input.lb-answer-input[data-name="${name}"]`);
  await box.fill(text);
}

async function check(ex) {
  await (await ex.$('button.lb-check')).click();
  return ex.getAttribute('data-result');
}

/// A number the checker must reject: well outside any tolerance of `x`.
function wrong(x) {
  return String(x === 0 ? 1 : x * 1.7 + Math.sign(x));
}

for (const file of labPages()) {
  test(`${file}: right and wrong answers`, async () => {
    const { page, problems } = await open(site.browser.context, site.server.url + file, site.server.url);
    // Exercises that compare with the student's own bench data need measurements: store a
    // plausible value for each (as the bench would) and reload.
    const measured = await page.evaluate(() => {
      const slug = document.querySelector('article.lb-lab').dataset.lab;
      const names = [...document.querySelectorAll('tr[data-measurement]')].map((r) => r.dataset.measurement);
      const m = Object.fromEntries(names.map((n, i) => [n, 0.3 + 0.01 * i]));
      if (names.length) localStorage.setItem(`loopbook:v1:measured:${slug}`, JSON.stringify(m));
      return m;
    });
    if (Object.keys(measured).length) {
      await page.reload();
      await page.waitForSelector('body[data-ready="true"]');
    }
    const vars = { ...(await values(page)), ...measured };
    const exercises = await page.$$('section.lb-exercise');
    for (const ex of exercises) {
      const id = await ex.getAttribute('id');
      const spec = JSON.parse(await ex.getAttribute('data-spec'));
      await ex.scrollIntoViewIfNeeded();
      if (spec.answer) {
        const expected = await evaluate(page, spec.answer, vars);
        await answer(ex, 'answer', wrong(expected));
        assert.equal(await check(ex), 'wrong', `${id}: ${wrong(expected)} was accepted (expected ${expected})`);
        const hint = await ex.$('.lb-exercise-hint');
        if (hint) assert.ok(await hint.isVisible(), `${id}: the hint shows after a wrong answer`);
        await answer(ex, 'answer', String(expected));
        assert.equal(await check(ex), 'right', `${id}: ${expected} was rejected`);
        await answer(ex, 'answer', 'not a number');
        assert.equal(await check(ex), 'unreadable', `${id}: text is not counted as an answer`);
      } else {
        for (const input of spec.inputs) {
          await answer(ex, input.name, String(await evaluate(page, input.example, vars)));
        }
        assert.equal(await check(ex), 'right', `${id}: the example design was rejected`);
        const passes = await ex.$$eval('.lb-checks li', (ls) => ls.map((l) => l.className));
        assert.equal(passes.length, spec.checks.length);
        assert.ok(passes.every((c) => c === 'lb-pass'));
        for (const input of spec.inputs) await answer(ex, input.name, '0');
        assert.equal(await check(ex), 'wrong', `${id}: all-zero gains passed every check`);
      }
      const reveal = await ex.$('button.lb-reveal');
      assert.ok(await reveal.isVisible(), `${id}: the solution can be revealed after an attempt`);
      await reveal.click();
      assert.ok(await (await ex.$('.lb-exercise-solution')).isVisible(), `${id}: the solution shows`);
    }
    assert.deepEqual(problems, []);
    await page.close();
  });
}

test('progress is kept across a reload and can be cleared', async () => {
  const file = labPages().find((f) => f.startsWith('hexamotor')) || labPages()[0];
  const { page, problems } = await open(site.browser.context, site.server.url + file, site.server.url);
  const vars = await values(page);
  let ex;
  let spec;
  for (const e of await page.$$('section.lb-exercise')) {
    spec = JSON.parse(await e.getAttribute('data-spec'));
    if (spec.answer) {
      ex = e;
      break;
    }
  }
  const id = await ex.getAttribute('id');
  const expected = await evaluate(page, spec.answer, vars);
  await answer(ex, 'answer', String(expected));
  assert.equal(await check(ex), 'right');
  await page.reload();
  await page.waitForSelector('body[data-ready="true"]');
  assert.equal(await page.inputValue(`#${id} input.lb-answer-input`), String(expected));
  assert.equal(await page.getAttribute(`#${id}`, 'data-result'), 'right');
  page.once('dialog', (d) => d.accept());
  await Promise.all([page.waitForNavigation(), page.click('button.lb-reset-progress')]);
  await page.waitForSelector('body[data-ready="true"]');
  assert.equal(await page.inputValue(`#${id} input.lb-answer-input`), '');
  assert.deepEqual(problems, []);
  await page.close();
});

test('unreadable saved progress is set aside and the page still works', async () => {
  const file = labPages().find((f) => f.startsWith('hexamotor')) || labPages()[0];
  const slug = file.replace(/\.html$/, '');
  const { page, problems } = await open(site.browser.context, site.server.url + file, site.server.url);
  const deep = '['.repeat(100000) + ']'.repeat(100000);
  const bad = ['{bad', 'null', '42', deep, '{"exercises": 5}', `{"exercises": {"x": ${deep}}}`, '{"sliders": {"a": {"K": "fast"}}}'];
  for (const text of bad) {
    await page.evaluate(([k, v]) => localStorage.setItem(k, v), [`loopbook:v1:lab:${slug}`, text]);
    await page.reload();
    await page.waitForSelector('body[data-ready="true"]');
    const ex = await page.$('section.lb-exercise');
    assert.equal(await ex.$eval('input.lb-answer-input', (i) => i.value), '', `stored ${text.slice(0, 30)}`);
    await answer(ex, 'answer', '0');
    assert.equal(await check(ex), 'wrong', `the page works after ${text.slice(0, 30)}`);
  }
  assert.deepEqual(problems, []);
  await page.close();
});

test('answers are read as students type numbers, and an ambiguous comma is refused', async () => {
  const file = labPages().find((f) => f.startsWith('hexamotor')) || labPages()[0];
  const { page, problems } = await open(site.browser.context, site.server.url + file, site.server.url);
  const ex = await page.$('section.lb-exercise');
  const feedback = async () => ex.$eval('.lb-feedback', (f) => f.textContent);
  // One thousand or one? Refused, with both ways of writing it.
  await answer(ex, 'answer', '1,000');
  assert.equal(await check(ex), 'unreadable');
  const said = await feedback();
  assert.match(said, /`1,000` is ambiguous/);
  assert.match(said, /write 1000 if the comma separates thousands, or 1\.0 \(or 1,0\) if it is a decimal comma/);
  // Thousands separated by a space, and the exponent form, are numbers (and wrong here).
  for (const text of ['1 000', '1e3', '1\u00a0000', '1000.0']) {
    await answer(ex, 'answer', text);
    assert.equal(await check(ex), 'wrong', `${text} is read as a number`);
  }
  // The right answer with a decimal comma is right.
  const spec = JSON.parse(await ex.getAttribute('data-spec'));
  const expected = await evaluate(page, spec.answer, await values(page));
  await answer(ex, 'answer', String(expected).replace('.', ','));
  assert.equal(await check(ex), 'right', `${expected} with a decimal comma`);
  assert.deepEqual(problems, []);
  await page.close();
});
