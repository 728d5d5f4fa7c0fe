// The playground's service worker: once the page has been loaded, it keeps working offline.
//
// Network first: every same-origin GET goes to the network as usual and a good answer is kept
// in the cache (so an online page is never stale); only when the network fails is the cached
// answer given. Pages are kept under their URL without the query (one page, many scenes). The
// page that registers the worker is not controlled by it yet, so main.js sends it the URLs that
// page fetched (the module, the policies chosen) to cache as well.
//
// The cache's name carries the build (`cargo xtask build-web` writes it in place of the
// placeholder below); a new build's worker deletes the caches of older ones.
const BUILD = '__REACHLAB_BUILD__';
const CACHE = `reachlab-${BUILD}`;

self.addEventListener('install', (event) => {
  event.waitUntil(self.skipWaiting());
});

self.addEventListener('activate', (event) => {
  event.waitUntil(
    (async () => {
      for (const name of await caches.keys()) {
        if (name.startsWith('reachlab-') && name !== CACHE) await caches.delete(name);
      }
    })(),
  );
});

function sameOrigin(url) {
  try {
    return new URL(url).origin === self.location.origin;
  } catch {
    return false;
  }
}

/** The URL `url` is cached under: without the query for pages. */
function keyOf(url, navigate) {
  const key = new URL(url);
  if (navigate) key.search = '';
  key.hash = '';
  return key.href;
}

/**
 * Keeps a copy of `response` under `key`, once its whole body has arrived. Chromium lists an
 * entry whose `put` is still streaming its body and drops it when the stream breaks: a download
 * cut midway (the network gone) must leave the cache as it was, and nothing half there.
 */
async function keep(key, response) {
  const body = await response.arrayBuffer();
  const { status, statusText, headers } = response;
  const cache = await caches.open(CACHE);
  await cache.put(key, new Response(body, { status, statusText, headers }));
}

async function networkFirst(request) {
  const navigate = request.mode === 'navigate';
  const key = keyOf(request.url, navigate);
  try {
    const response = await fetch(request);
    if (response.ok && response.type === 'basic') keep(key, response.clone()).catch(() => {});
    return response;
  } catch (error) {
    const cached = await caches.match(key, { cacheName: CACHE });
    if (cached) return cached;
    throw error;
  }
}

self.addEventListener('fetch', (event) => {
  const { request } = event;
  if (request.method !== 'GET' || !sameOrigin(request.url)) return;
  event.respondWith(networkFirst(request));
});

/**
 * Caches `urls` (same-origin, not cached yet) for a page the worker does not control. One
 * request at a time, in the order asked: the messages of one page overlap (its first list and
 * what its observer reports), and two downloads of one file must not race.
 */
let queue = Promise.resolve();
function cacheAll(urls) {
  const job = queue.then(async () => {
    const cache = await caches.open(CACHE);
    for (const url of urls) {
      if (typeof url !== 'string' || !sameOrigin(url)) continue;
      const key = keyOf(url, false);
      if (await cache.match(key)) continue;
      try {
        const response = await fetch(url);
        if (response.ok) await keep(key, response);
      } catch {
        // Offline already, or gone: nothing to keep.
      }
    }
  });
  queue = job.catch(() => {});
  return queue;
}

self.addEventListener('message', (event) => {
  if (event.data?.type === 'cache' && Array.isArray(event.data.urls)) {
    event.waitUntil(cacheAll(event.data.urls));
  }
});
