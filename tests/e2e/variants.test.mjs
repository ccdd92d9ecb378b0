// A student ID gives that student's numbers, in the text and in the checker.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { open, labPages, values, evaluate, useSite } from './helpers.mjs';

const site = useSite();

/// The lab format's tolerance rule (`docs/lab-format.md`): "2%", "0.01" or "2% or 0.01".
function accepts(tolerance, expected, given) {
  const err = Math.abs(given - expected);
  return String(tolerance ?? '2%')
    .split(' or ')
    .some((part) => (part.trim().endsWith('%') ? err <= (parseFloat(part) / 100) * Math.abs(expected) : err <= parseFloat(part)));
}

test('a student ID changes the numbers and the checker follows', async () => {
  const file = labPages().find((f) => f.startsWith('hexamotor')) || labPages()[0];
  const { page, problems } = await open(site.browser.context, site.server.url + file, site.server.url);
  const params = JSON.parse(await page.getAttribute('article.lb-lab', 'data-params'));
  const varied = params.filter((p) => p.variant);
  assert.ok(varied.length > 0, 'the lab has per-student parameters');
  const defaults = await values(page);
  await page.fill('input.lb-student-id', 'S-20231234');
  await Promise.all([page.waitForNavigation(), page.click('button.lb-student-apply')]);
  await page.waitForSelector('body[data-ready="true"]');
  const mine = await values(page);
  assert.equal(await page.getAttribute('article.lb-lab', 'data-student'), 'S-20231234');
  const changed = varied.filter((p) => mine[p.name] !== defaults[p.name]);
  assert.ok(changed.length > 0, 'some parameter differs from the default');
  for (const p of varied) {
    assert.ok(mine[p.name] >= p.variant[0] && mine[p.name] <= p.variant[1], `${p.name} = ${mine[p.name]} is in its range`);
    const shown = await page.$$eval(`.lb-param[data-param="${p.name}"]`, (s) => s.map((e) => e.textContent));
    assert.ok(shown.every((t) => Number(t) === mine[p.name]), `${p.name} shows ${shown[0]}`);
  }
  // An answer that depends on a changed parameter: the student's value is right, the default
  // one is wrong.
  let tested = 0;
  // Exercises on the student's own bench data are checked in labbench.test.mjs.
  const measurements = await page.$$eval('tr[data-measurement]', (rs) => rs.map((r) => r.dataset.measurement));
  const ownData = (answer) => measurements.some((m) => new RegExp(`\\b${m}\\b`).test(answer));
  for (const ex of await page.$$('section.lb-exercise')) {
    const spec = JSON.parse(await ex.getAttribute('data-spec'));
    if (!spec.answer || ownData(spec.answer)) continue;
    const theirs = await evaluate(page, spec.answer, mine);
    const standard = await evaluate(page, spec.answer, defaults);
    if (accepts(spec.tolerance, theirs, standard)) continue;
    await ex.$eval('input.lb-answer-input', (i, v) => (i.value = v), String(standard));
    await ex.$eval('button.lb-check', (b) => b.click());
    assert.equal(await ex.getAttribute('data-result'), 'wrong', `${spec.id}: the default answer passed for this student`);
    await ex.$eval('input.lb-answer-input', (i, v) => (i.value = v), String(theirs));
    await ex.$eval('button.lb-check', (b) => b.click());
    assert.equal(await ex.getAttribute('data-result'), 'right', `${spec.id}: the student's answer failed`);
    tested++;
  }
  assert.ok(tested > 0, 'some answer depends on the student');
  // Clearing the ID returns to the defaults.
  await page.fill('input.lb-student-id', '');
  await Promise.all([page.waitForNavigation(), page.click('button.lb-student-apply')]);
  await page.waitForSelector('body[data-ready="true"]');
  assert.deepEqual(await values(page), defaults);
  assert.deepEqual(problems, []);
  await page.close();
});
