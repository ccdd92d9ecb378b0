// The lab bench's journal: every batch of samples is written to IndexedDB as it arrives, so that
// a reload, a crash or a closed tab loses at most the batch in flight, and the page offers the
// recording again on return. The bench module calls begin/append/end; main.js lists what an
// earlier visit left unfinished. Errors (a full disk, a refused database) reject the promises,
// and the callers show them.

// The library (the lab's completed runs and the files loaded into its experiments) is at the
// end; the bench module is handed this module itself as its journal.
import * as journal from './recordings.js';

const DB = 'loopbook-recordings';
let opened = null;

function db() {
  opened ??= new Promise((resolve, reject) => {
    const r = indexedDB.open(DB, 1);
    r.onupgradeneeded = () => {
      const d = r.result;
      d.createObjectStore('runs', { keyPath: 'key' });
      d.createObjectStore('chunks', { autoIncrement: true }).createIndex('key', 'key');
    };
    r.onsuccess = () => resolve(r.result);
    r.onerror = () => reject(r.error);
  });
  return opened;
}

async function tx(stores, mode, work) {
  const d = await db();
  return new Promise((resolve, reject) => {
    const t = d.transaction(stores, mode);
    let out;
    t.oncomplete = () => resolve(out);
    t.onerror = () => reject(t.error);
    t.onabort = () => reject(t.error || new Error('the browser aborted the write'));
    out = work(t);
  });
}

/// A new recording: `run` is { key, lab, exp, title, date, meta } (meta: the bench's JSON).
export function begin(run) {
  return tx(['runs'], 'readwrite', (t) => t.objectStore('runs').put({ ...run, state: 'recording' }));
}

/// One batch of samples (a Float64Array, 7 numbers per sample).
export function append(key, data) {
  return tx(['chunks'], 'readwrite', (t) => t.objectStore('chunks').add({ key, data }));
}

/// The recording ended (`complete` or `stopped`): it is no longer offered as interrupted.
/// `starts` (a Float64Array) says when each of its runs began, for a sweep's analysis.
export function end(key, state, starts) {
  return tx(['runs'], 'readwrite', (t) => {
    const store = t.objectStore('runs');
    const g = store.get(key);
    g.onsuccess = () => {
      if (!g.result) return;
      let meta = g.result.meta;
      if (starts && starts.length > 1) meta = JSON.stringify({ ...JSON.parse(meta), run_starts_s: Array.from(starts) });
      store.put({ ...g.result, meta, state });
    };
  });
}

/// Forgets a recording and its samples.
export function remove(key) {
  return tx(['runs', 'chunks'], 'readwrite', (t) => {
    t.objectStore('runs').delete(key);
    const c = t.objectStore('chunks').index('key').openCursor(IDBKeyRange.only(key));
    c.onsuccess = () => {
      const cur = c.result;
      if (cur) {
        cur.delete();
        cur.continue();
      }
    };
  });
}

/// The runs of `lab` whose state passes `keep`, each with its samples.
async function runs(lab, keep) {
  const found = await tx(['runs'], 'readonly', (t) => {
    const out = [];
    const c = t.objectStore('runs').openCursor();
    c.onsuccess = () => {
      const cur = c.result;
      if (!cur) return;
      if (cur.value.lab === lab && keep(cur.value.state)) out.push(cur.value);
      cur.continue();
    };
    return out;
  });
  for (const run of found) {
    const parts = await tx(['chunks'], 'readonly', (t) => {
      const out = [];
      const c = t.objectStore('chunks').index('key').openCursor(IDBKeyRange.only(run.key));
      c.onsuccess = () => {
        const cur = c.result;
        if (!cur) return;
        out.push(cur.value.data);
        cur.continue();
      };
      return out;
    });
    const n = parts.reduce((a, p) => a + p.length, 0);
    const data = new Float64Array(n);
    let at = 0;
    for (const p of parts) {
      data.set(p, at);
      at += p.length;
    }
    run.data = data;
  }
  return found;
}

/// The recordings of `lab` that an earlier visit left unfinished, each with its samples.
export function interrupted(lab) {
  return runs(lab, (state) => state === 'recording');
}

/// Offers each interrupted recording of `lab` after the bench bar: save as CSV, JSON or
/// MAT-file (through the bench module, which `load()` brings), or discard.
export async function offer(bar, lab, load) {
  for (const run of await interrupted(lab)) {
    const samples = Math.floor(run.data.length / 7);
    if (samples === 0) {
      await remove(run.key);
      continue;
    }
    const p = document.createElement('p');
    p.className = 'lb-bench-recovered';
    p.setAttribute('role', 'status');
    p.dataset.key = run.key;
    p.dataset.samples = String(samples);
    p.append(`A recording was interrupted and kept: ${run.title} (${samples} samples, started ${run.date}). `);
    const said = document.createElement('span');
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
          .catch((err) => (said.textContent = ' Not saved: ' + String(err && err.message ? err.message : err))),
      );
      p.append(b);
    }
    const drop = document.createElement('button');
    drop.type = 'button';
    drop.className = 'lb-btn';
    drop.dataset.discard = '';
    drop.textContent = 'Discard';
    drop.addEventListener('click', () => remove(run.key).then(() => p.remove()));
    p.append(drop, said);
    bar.after(p);
  }
  await mark(bar, lab);
}

// ---- The library: the lab's recordings kept in this browser ----
// Completed and stopped runs (the journal's entries) and recording files loaded into an
// experiment (kept as the recording's JSON, marked with the file's name). The list opens under
// the bench bar; describing, showing, exporting and loading need the bench module, which
// `load()` brings on first use (no bench needs to be connected).

// The library's look, with the module (the lab pages' own style sheet stays light).
if (!document.querySelector('link[data-recordings]')) {
  const css = document.createElement('link');
  css.rel = 'stylesheet';
  css.href = new URL('./recordings.css', import.meta.url).href;
  css.dataset.recordings = '';
  document.head.append(css);
}

const kept = (state) => state === 'complete' || state === 'stopped' || state === 'imported';
const text = (err) => String(err && err.message ? err.message : err);

/// The recordings of `lab` in the library, newest first.
export async function list(lab) {
  const found = await runs(lab, kept);
  return found.sort((a, b) => (a.date < b.date ? 1 : a.date > b.date ? -1 : 0));
}

/// Gives a recording a new name (its title in the list and the label of its exports).
export function rename(key, title) {
  return tx(['runs'], 'readwrite', (t) => {
    const store = t.objectStore('runs');
    const g = store.get(key);
    g.onsuccess = () => {
      if (g.result) store.put({ ...g.result, title });
    };
  });
}

/// Keeps a recording loaded from a file: `run` is { key, lab, exp, title, date, file, recording }.
export function keep(run) {
  return tx(['runs'], 'readwrite', (t) => t.objectStore('runs').put({ ...run, state: 'imported', meta: '' }));
}

// The bench module's arguments for a recording: the journal's metadata and samples, or a loaded
// file's JSON.
const entry = (run) => [run.recording ? '' : run.meta || '', run.recording ? new Float64Array(0) : run.data, run.recording || ''];

/// Shows on the bar's Recordings button how many recordings this browser keeps for `lab`.
export async function mark(bar, lab) {
  const button = bar.querySelector('[data-bench-library]');
  if (!button) return;
  const n = (await list(lab)).length;
  button.dataset.count = String(n);
  button.textContent = n ? `Recordings (${n})` : 'Recordings';
}

function el(tag, className, content) {
  const e = document.createElement(tag);
  if (className) e.className = className;
  if (content !== undefined) e.textContent = content;
  return e;
}

function button(label, data) {
  const b = el('button', 'lb-btn', label);
  b.type = 'button';
  for (const [k, v] of Object.entries(data)) b.dataset[k] = v;
  return b;
}

/// Opens or closes the list of `lab`'s recordings under the bench bar.
export async function library(bar, lab, load) {
  const toggle = bar.querySelector('[data-bench-library]');
  let panel = document.getElementById('lb-recordings');
  if (panel && !panel.hidden) {
    panel.hidden = true;
    toggle?.setAttribute('aria-expanded', 'false');
    return;
  }
  if (!panel) {
    panel = el('section', 'lb-recordings');
    panel.id = 'lb-recordings';
    panel.setAttribute('aria-label', 'Recordings kept in this browser');
    bar.after(panel);
    // A run that measured something is in the list at once.
    const p = panel;
    document.querySelector('article.lb-lab')?.addEventListener('lb-measured', () => {
      mark(bar, lab).catch(() => {});
      if (!p.hidden) refresh(p, bar, lab, load);
    });
  }
  panel.hidden = false;
  toggle?.setAttribute('aria-expanded', 'true');
  await refresh(panel, bar, lab, load);
}

async function refresh(panel, bar, lab, load) {
  panel.replaceChildren(el('h2', '', 'Recordings kept in this browser'));
  const said = el('p', 'lb-recordings-message');
  said.setAttribute('role', 'status');
  const say = (msg, level = 'error') => {
    said.textContent = msg;
    said.dataset.level = level;
  };
  panel.append(said);
  let found;
  let m;
  try {
    [found, m] = await Promise.all([list(lab), load()]);
  } catch (err) {
    say('The recordings could not be read: ' + text(err) + '.');
    return;
  }
  panel.dataset.ready = 'true';
  if (found.length === 0) {
    say('No recordings yet: run an experiment, or load a recording file into one.', 'info');
    return;
  }
  const ul = el('ul', 'lb-recordings-list');
  for (const run of found) {
    const li = el('li', 'lb-recording');
    li.dataset.key = run.key;
    li.dataset.exp = run.exp;
    li.dataset.state = run.state;
    const name = el('input', 'lb-recording-name');
    name.type = 'text';
    name.value = run.title;
    name.setAttribute('aria-label', 'Name of the recording');
    const renameButton = button('Rename', { rename: '' });
    renameButton.addEventListener('click', () => {
      const title = name.value.trim();
      if (!title) return say('Give the recording a name first.', 'warn');
      rename(run.key, title)
        .then(() => {
          run.title = title;
          say(`Renamed: ${title}.`, 'info');
        })
        .catch((err) => say('Not renamed: ' + text(err) + '.'));
    });
    li.append(name, renameButton);
    if (run.state === 'imported') li.append(el('span', 'lb-recording-origin', `loaded from the file ${run.file}`));
    if (run.state === 'stopped') li.append(el('span', 'lb-recording-origin', 'stopped before its end'));
    const dl = el('dl', 'lb-recording-meta');
    try {
      for (const [k, v] of JSON.parse(m.lab_bench_describe(...entry(run)))) {
        dl.append(el('dt', '', k), el('dd', '', v));
      }
    } catch (err) {
      dl.append(el('dt', '', 'unreadable'), el('dd', '', text(err)));
    }
    li.append(dl);
    const show = button('Show in its experiment', { show: '' });
    show.addEventListener('click', () => {
      try {
        m.lab_bench_show(journal, ...entry(run), run.title);
        say(`Shown in its experiment: ${run.title}.`, 'info');
        document.getElementById('exp-' + run.exp)?.scrollIntoView({ block: 'start' });
      } catch (err) {
        say('Not shown: ' + text(err) + '.');
      }
    });
    li.append(show);
    for (const [format, label] of [['csv', 'CSV'], ['json', 'JSON'], ['mat', 'MAT-file']]) {
      const b = button(label, { format });
      b.addEventListener('click', () => {
        try {
          m.lab_bench_export(...entry(run), run.title, format, `${lab}-${run.exp}`);
        } catch (err) {
          say('Not saved: ' + text(err) + '.');
        }
      });
      li.append(b);
    }
    const drop = button('Delete', { delete: '' });
    drop.addEventListener('click', () =>
      remove(run.key)
        .then(() => {
          li.remove();
          say(`Deleted: ${run.title}.`, 'info');
          return mark(bar, lab);
        })
        .catch((err) => say('Not deleted: ' + text(err) + '.')),
    );
    li.append(drop);
    ul.append(li);
  }
  panel.append(ul);
}

/// Loads the file chosen in `input` (in an experiment's section) into that experiment and, if
/// the experiment took it, keeps it in the library.
export async function importFile(input, bar, lab, load) {
  const file = input.files && input.files[0];
  const section = input.closest('section.lb-experiment');
  if (!file || !section) return;
  const status = () => section.querySelector('.lb-experiment-status');
  const exp = JSON.parse(section.dataset.spec || '{}').id || '';
  const bytes = new Uint8Array(await file.arrayBuffer());
  input.value = '';
  const m = await load();
  const json = m.lab_bench_import(journal, exp, file.name, bytes);
  if (json === undefined || json === null) return;
  const date = new Date().toISOString();
  const title = `${file.name} (loaded ${date.slice(0, 10)})`;
  try {
    await keep({ key: `${lab}/${exp}/file/${date}`, lab, exp, title, date, file: file.name, recording: json });
    await mark(bar, lab);
  } catch (err) {
    const s = status();
    if (s) s.textContent += ` It is not kept in this browser's library: ${text(err)}.`;
    return;
  }
  const panel = document.getElementById('lb-recordings');
  if (panel && !panel.hidden) await refresh(panel, bar, lab, load);
}

/// What `main.js` hands over: the bar's Recordings button, a file input of an experiment, or the
/// report's button (clicked again once every experiment has its part, which then joins the
/// report).
export async function use(target, bar, load) {
  const lab = document.querySelector('article.lb-lab')?.dataset.lab || '';
  if (target.matches('[data-bench-library]')) return library(bar, lab, load);
  if (target.matches('[data-recording-import]')) return importFile(target, bar, lab, load);
  let failed = null;
  await prepareReport(lab, load).catch((err) => (failed = err));
  target.dataset.experiments = 'ready';
  target.click();
  delete target.dataset.experiments;
  const report = document.getElementById('lb-report');
  const parts = document.querySelectorAll('section.lb-experiment .lb-experiment-report');
  if (report && parts.length) {
    report.append(el('h2', '', 'Experiments'));
    for (const p of parts) {
      const c = p.cloneNode(true);
      c.hidden = false;
      report.append(c);
    }
  }
  if (failed) throw failed;
}

/// Before the lab report: each experiment not shown on this visit gets its part from its newest
/// recording in the library. Nothing loads when the library holds none.
async function prepareReport(lab, load) {
  if (!('indexedDB' in window)) return;
  const found = await list(lab);
  const todo = [];
  for (const section of document.querySelectorAll('section.lb-experiment')) {
    if (section.querySelector('.lb-experiment-report')) continue;
    const exp = JSON.parse(section.dataset.spec || '{}').id;
    // The newest that ran to its end (or was loaded from a file), else the newest.
    const run = found.find((r) => r.exp === exp && r.state !== 'stopped') || found.find((r) => r.exp === exp);
    if (run) todo.push(run);
  }
  if (todo.length === 0) return;
  const m = await load();
  const failed = [];
  for (const run of todo) {
    try {
      m.lab_bench_fragment(journal, ...entry(run), run.title);
    } catch (err) {
      failed.push(`${run.title}: ${text(err)}`);
    }
  }
  if (failed.length) throw new Error('the report lacks the experiments of ' + failed.join('; '));
}
