// Loopbook lab bench bootstrap: load the wasm module and hand the bench page to it.
function banner(text) {
  const div = document.createElement('div');
  div.className = 'lb-banner lb-banner-error';
  div.setAttribute('role', 'alert');
  div.textContent = text;
  document.body.prepend(div);
}

import('./pkg/loopbook_bench.js')
  .then(async (m) => {
    await m.default();
    m.bench_mount();
  })
  .catch((err) => {
    banner('The bench could not start: ' + String(err && err.message ? err.message : err));
    console.error(err);
  });
