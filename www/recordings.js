// The lab bench's journal: every batch of samples is written to IndexedDB as it arrives, so that
// a reload, a crash or a closed tab loses at most the batch in flight, and the page offers the
// recording again on return. The bench module calls begin/append/end; main.js lists what an
// earlier visit left unfinished. Errors (a full disk, a refused database) reject the promises,
// and the callers show them.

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
export function end(key, state) {
  return tx(['runs'], 'readwrite', (t) => {
    const store = t.objectStore('runs');
    const g = store.get(key);
    g.onsuccess = () => {
      if (g.result) store.put({ ...g.result, state });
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

/// The recordings of `lab` that an earlier visit left unfinished, each with its samples.
export async function interrupted(lab) {
  const runs = await tx(['runs'], 'readonly', (t) => {
    const out = [];
    const c = t.objectStore('runs').openCursor();
    c.onsuccess = () => {
      const cur = c.result;
      if (!cur) return;
      if (cur.value.lab === lab && cur.value.state === 'recording') out.push(cur.value);
      cur.continue();
    };
    return out;
  });
  for (const run of runs) {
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
  return runs;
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
}
