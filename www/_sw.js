// Loopbook's service worker: the whole built site, cached on the first visit, so that every
// page works offline afterwards. `cargo xtask build` writes this file from www/_sw.js with the
// list of every file it built and a cache name made from their contents, so a new build is a
// new cache, filled whole before it is used, and never mixed with the old one.
//
// A new version waits: pages already open keep the version they started with (this worker
// serves them from its own cache) until the student accepts the page's offer to reload, which
// posts `skip-waiting`. Only then does the new worker take over and delete the old caches.
// Progress and recordings live in localStorage and IndexedDB, which a cache change never
// touches.

const VERSION = '{{version}}';
const CACHE = `loopbook-${VERSION}`;
const FILES = {{files}};

// The site's own folder (this file sits at its top), so that it works under any sub-path.
const ROOT = new URL('./', self.location.href).href;

self.addEventListener('install', (event) => {
  // Every file, or none: a cache missing one would break a page offline.
  event.waitUntil(
    caches.open(CACHE).then((cache) => cache.addAll(FILES.map((f) => new Request(ROOT + f, { cache: 'reload' })))),
  );
});

self.addEventListener('activate', (event) => {
  event.waitUntil(
    caches
      .keys()
      .then((keys) => Promise.all(keys.filter((k) => k.startsWith('loopbook-') && k !== CACHE).map((k) => caches.delete(k))))
      .then(() => self.clients.claim()),
  );
});

self.addEventListener('message', (event) => {
  if (event.data === 'skip-waiting') self.skipWaiting();
  if (event.data === 'version' && event.source) event.source.postMessage({ version: VERSION });
});

// The cached copy of a request for this site: the folder itself is its index page, and a
// query string (a page's state in its URL) does not make another file.
async function cached(request) {
  const cache = await caches.open(CACHE);
  const url = new URL(request.url);
  url.search = '';
  url.hash = '';
  let key = url.href;
  if (key === ROOT || key.endsWith('/')) key += 'index.html';
  return cache.match(key);
}

self.addEventListener('fetch', (event) => {
  const { request } = event;
  if (request.method !== 'GET' || !request.url.startsWith(ROOT)) return;
  event.respondWith(
    cached(request).then(async (hit) => {
      if (hit) return hit;
      try {
        return await fetch(request);
      } catch (err) {
        // Offline and not cached: a page the build does not have.
        if (request.mode === 'navigate') {
          const missing = await caches.open(CACHE).then((c) => c.match(ROOT + '404.html'));
          if (missing) return missing;
        }
        throw err;
      }
    }),
  );
});
