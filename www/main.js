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

// Reads a file a student imports; the reader (import.js and its wasm module) loads on first use.
const readMeasured = (file, done) =>
  import('./import.js').then(
    (m) => m.readMeasured(file, done),
    (err) => done(null, null, null, 'the file reader could not be loaded: ' + err.message),
  );

// A lab page names its module, built with the figure kinds that page has and no others (see
// crates/xtask/src/web/site.rs).
const module = document.body.dataset.module || '';

if (page === 'lab' && !/^loopbook_lab[a-z_]*$/.test(module)) {
  banner('This page could not start its interactive parts: it names no module to load.');
} else if (page === 'lab') {
  import(`./pkg/${module}.js`)
    .then(async (m) => {
      await m.default();
      m.start(readMeasured);
    })
    .catch((err) => {
      banner('This page could not start its interactive parts: ' + String(err && err.message ? err.message : err));
      console.error(err);
    });
} else {
  document.body.dataset.ready = 'true';
}

// A lab with a bench: its module (the bench, the protocol, the virtual bench) loads on the
// first click on a connect button. The port chooser must open inside the click, so for the
// Arduino the request is made here and handed over.
const bar = document.querySelector('.lb-bench-bar');
let bench = null;
const load = () => {
  bench ??= import('./pkg/loopbook_bench.js').then(async (m) => {
    await m.default();
    return m;
  });
  return bench;
};
if (bar) {
  for (const button of bar.querySelectorAll('[data-bench-connect]')) {
    button.addEventListener('click', () => {
      const kind = button.dataset.benchConnect;
      let port = null;
      if (kind === 'serial') {
        if (!('serial' in navigator)) {
          banner('This browser has no Web Serial: use the virtual bench here, or Chrome or Edge to connect the Arduino.');
          return;
        }
        port = navigator.serial.requestPort();
      }
      Promise.all([load(), import('./recordings.js')])
        .then(([m, journal]) => m.lab_bench_mount(kind, port, journal))
        .catch((err) => {
          banner('The bench could not start: ' + String(err && err.message ? err.message : err));
          console.error(err);
        });
    });
  }
}

// Recordings that an earlier visit left unfinished (a reload, a crash, a closed tab mid-run):
// offered under the bar until saved or discarded.
if (bar && 'indexedDB' in window) {
  const lab = document.querySelector('article.lb-lab')?.dataset.lab || '';
  import('./recordings.js')
    .then((journal) => journal.interrupted(lab).then((runs) => ({ journal, runs })))
    .then(({ journal, runs }) => {
      for (const run of runs) {
        const samples = Math.floor(run.data.length / 7);
        if (samples === 0) {
          journal.remove(run.key);
          continue;
        }
        const p = document.createElement('p');
        p.className = 'lb-bench-recovered';
        p.setAttribute('role', 'status');
        p.dataset.key = run.key;
        p.dataset.samples = String(samples);
        p.append(`A recording was interrupted and kept: ${run.title} (${samples} samples, started ${run.date}). `);
        const name = `${lab}-${run.exp}-recovered`;
        for (const [format, label] of [['csv', 'Save as CSV'], ['json', 'JSON'], ['mat', 'MAT-file']]) {
          const b = document.createElement('button');
          b.type = 'button';
          b.className = 'lb-btn';
          b.dataset.format = format;
          b.textContent = label;
          b.addEventListener('click', () =>
            load()
              .then((m) => m.lab_bench_save_recovered(run.meta, run.data, format, name))
              .catch((err) => banner('The recording could not be saved: ' + String(err && err.message ? err.message : err))),
          );
          p.append(b);
        }
        const drop = document.createElement('button');
        drop.type = 'button';
        drop.className = 'lb-btn';
        drop.dataset.discard = '';
        drop.textContent = 'Discard';
        drop.addEventListener('click', () => journal.remove(run.key).then(() => p.remove()));
        p.append(drop);
        bar.after(p);
      }
    })
    .catch((err) => banner('The recordings kept in this browser could not be read: ' + String(err && err.message ? err.message : err)));
}
