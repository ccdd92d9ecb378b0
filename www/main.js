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
      deferFigures();
    })
    .catch((err) => {
      banner('This page could not start its interactive parts: ' + String(err && err.message ? err.message : err));
      console.error(err);
    });
} else {
  document.body.dataset.ready = 'true';
}

// Figures of the kinds the page's module lacks (block models, filters, identification: see
// DEFERRED in crates/xtask/src/web/site.rs) come from a second module, loaded when the first of
// them scrolls into view, so that the page's first load stays within its budget.
function deferFigures() {
  const deferred = document.body.dataset.deferredModule || '';
  const waiting = [...document.querySelectorAll('figure.lb-figure[data-deferred="waiting"]')];
  if (!deferred || waiting.length === 0) return;
  if (!/^loopbook_lab[a-z_]*$/.test(deferred)) {
    banner('This page could not load the module of some of its figures: its name is not one.');
    return;
  }
  let loading = null;
  const load = () => {
    loading ??= import(`./pkg/${deferred}.js`)
      .then(async (m) => {
        await m.default();
        m.start_deferred(readMeasured);
      })
      .catch((err) => {
        banner('Some figures of this page could not start: ' + String(err && err.message ? err.message : err));
        console.error(err);
      });
    return loading;
  };
  if (!('IntersectionObserver' in window)) {
    load();
    return;
  }
  const seen = new IntersectionObserver(
    (entries) => {
      if (entries.some((e) => e.isIntersecting)) {
        seen.disconnect();
        load();
      }
    },
    { rootMargin: '0px' },
  );
  for (const f of waiting) seen.observe(f);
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
// A port this site was allowed before (getPorts()) is offered again without the chooser, so a
// reload or another page does not ask each time; "Another port…" still asks.
let granted = null;
const [connect, other] = bar ? bar.querySelectorAll('[data-bench-connect="serial"]') : [];
if (bar && !navigator.serial) {
  bar.querySelector('.lb-bench-noserial').hidden = false;
  for (const b of [connect, other, bar.querySelector('[data-bench-baud]')]) b.disabled = b.dataset.unavailable = true;
} else if (bar) {
  navigator.serial.getPorts().then(([p]) => {
    granted ??= p;
    if (granted) {
      connect.textContent = 'Reconnect the Arduino';
      connect.dataset.known = 'true';
      other.hidden = false;
    }
  });
}
if (bar) {
  for (const button of bar.querySelectorAll('[data-bench-connect]')) {
    button.addEventListener('click', () => {
      const kind = button.dataset.benchConnect;
      let port = null;
      if (kind === 'serial') {
        if (!navigator.serial) return;
        port = granted && !button.dataset.choose ? Promise.resolve(granted) : navigator.serial.requestPort();
        port.then((p) => (granted = p), () => {});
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

// The recordings library, a recording file loaded into an experiment and, before the report,
// each experiment's part: recordings.js takes the element, loaded on first use.
if (bar) {
  const use = (el) => import('./recordings.js').then((j) => j.use(el, bar, load)).catch((err) => banner('The recordings could not be used: ' + err.message));
  addEventListener('click', (e) => {
    const el = e.target.closest('[data-bench-library],.lb-export:not([data-experiments])');
    if (el?.matches('.lb-export')) e.stopImmediatePropagation();
    if (el) use(el);
  }, true);
  addEventListener('change', (e) => e.target.matches('[data-recording-import]') && use(e.target));
}

// Recordings that an earlier visit left unfinished (a reload, a crash, a closed tab mid-run)
// are offered under the bar; the journal's code loads only when this browser has one.
if (bar && 'indexedDB' in window) {
  const lab = document.querySelector('article.lb-lab')?.dataset.lab || '';
  const has = indexedDB.databases
    ? indexedDB.databases().then((dbs) => dbs.some((d) => d.name === 'loopbook-recordings'))
    : Promise.resolve(true);
  has
    .then((yes) => yes && import('./recordings.js').then((journal) => journal.offer(bar, lab, load)))
    .catch((err) => banner('The recordings kept in this browser could not be read: ' + String(err && err.message ? err.message : err)));
}

// Offline: the service worker (sw.js, written by `cargo xtask build`) caches the whole site on
// the first visit. When a new version has been deployed, its worker fills its cache and waits;
// the page says so and reloads only when the student asks, so nothing changes under an open lab.
if ('serviceWorker' in navigator && location.protocol !== 'file:') {
  let accepted = false;
  const offer = (worker) => {
    if (document.querySelector('.lb-update')) return;
    const div = document.createElement('div');
    div.className = 'lb-banner lb-update';
    div.setAttribute('role', 'status');
    div.textContent = 'A new version of this book is ready. Your answers and recordings stay. ';
    const button = document.createElement('button');
    button.className = 'lb-btn lb-update-reload';
    button.textContent = 'Reload to use it';
    button.addEventListener('click', () => {
      accepted = true;
      worker.postMessage('skip-waiting');
    });
    div.append(button);
    document.body.prepend(div);
  };
  navigator.serviceWorker.addEventListener('controllerchange', () => {
    if (accepted) location.reload();
  });
  // After the page has loaded: the worker then fetches the rest of the site for offline use
  // without competing with this page's own files.
  const register = () => navigator.serviceWorker
    .register('./sw.js')
    .then((reg) => {
      if (reg.waiting && navigator.serviceWorker.controller) offer(reg.waiting);
      reg.addEventListener('updatefound', () => {
        const worker = reg.installing;
        if (!worker) return;
        worker.addEventListener('statechange', () => {
          if (worker.state === 'installed' && navigator.serviceWorker.controller) offer(worker);
        });
      });
      document.body.dataset.offline = 'registered';
    })
    .catch((err) => {
      // A site served without HTTPS (other than localhost) cannot register a worker: it still
      // works online.
      console.warn('offline copy unavailable: ' + String(err && err.message ? err.message : err));
    });
  if (document.readyState === 'complete') register();
  else window.addEventListener('load', register, { once: true });
}
