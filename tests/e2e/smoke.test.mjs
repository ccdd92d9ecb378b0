import { test } from 'node:test';
import assert from 'node:assert/strict';
import { DIST, serve, launch, open } from './helpers.mjs';

test('index loads cleanly', async () => {
  const server = await serve(DIST);
  const browser = await launch();
  try {
    const { page, problems } = await open(browser.context, server.url + 'index.html', server.url);
    assert.match(await page.textContent('.lb-footer'), /v\d+\.\d+/);
    assert.deepEqual(problems, []);
  } finally {
    await browser.close();
    await server.close();
  }
});
