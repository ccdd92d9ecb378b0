// Loopbook bootstrap: load the wasm module and hand the page to it.
import init, { start } from './pkg/loopbook_web.js';

function banner(text) {
  const div = document.createElement('div');
  div.className = 'lb-banner lb-banner-error';
  div.setAttribute('role', 'alert');
  div.textContent = text;
  document.body.prepend(div);
}

init()
  .then(() => start())
  .catch((err) => {
    banner('This page could not start its interactive parts: ' + String(err && err.message ? err.message : err));
    console.error(err);
  });
