// Loopbook bootstrap: load the wasm module and hand the page to it. Pages with nothing to
// bring to life (the contents, the 404 page) do not load it at all.
const page = document.body.dataset.page;

function banner(text) {
  const div = document.createElement('div');
  div.className = 'lb-banner lb-banner-error';
  div.setAttribute('role', 'alert');
  div.textContent = text;
  document.body.prepend(div);
}

const message = (err) => String(err && err.message ? err.message : err);

// Reads a file a student imports (measured data) with the import module, its own wasm module,
// loaded the first time, since most visits never import anything. Answers through
// `done(t, u, y, source)`, or `done(null, null, null, message)`.
let importer;
function readMeasured(file, done) {
  importer ??= import('./pkg/loopbook_import.js')
    .then(async (m) => {
      await m.default();
      return m;
    })
    .catch((err) => {
      importer = undefined;
      throw new Error('the file reader could not be loaded: ' + message(err));
    });
  Promise.all([importer, file.arrayBuffer()])
    .then(([m, buffer]) => m.read_measured(new Uint8Array(buffer), file.name))
    .then(
      (r) => done(r.t, r.u, r.y, r.source),
      (err) => done(null, null, null, message(err)),
    );
}

if (page === 'lab') {
  import('./pkg/loopbook_web.js')
    .then(async (m) => {
      await m.default();
      m.start(readMeasured);
    })
    .catch((err) => {
      banner('This page could not start its interactive parts: ' + message(err));
      console.error(err);
    });
} else {
  document.body.dataset.ready = 'true';
}
