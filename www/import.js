// The import of measured data, loaded the first time a student imports a file: the table reader
// is its own wasm module (pkg/loopbook_import*), which most visits never need.
// `readMeasured(file, done)` answers through `done(t, u, y, source)` with Float64Array columns
// (u null for two columns) and what was detected, or `done(null, null, null, message)`.
const message = (err) => String(err && err.message ? err.message : err);

let reader;

export function readMeasured(file, done) {
  reader ??= import('./pkg/loopbook_import.js')
    .then(async (m) => {
      await m.default();
      return m;
    })
    .catch((err) => {
      reader = undefined;
      throw new Error('the file reader could not be loaded: ' + message(err));
    });
  Promise.all([reader, file.arrayBuffer()])
    .then(([m, buffer]) => m.read_measured(new Uint8Array(buffer), file.name))
    .then(
      (r) => done(r.t, r.u, r.y, r.source),
      (err) => done(null, null, null, message(err)),
    );
}
