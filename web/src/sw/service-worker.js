// MOLADIS service worker: every file of the build (app shell, every page chunk, three.js and
// plotly) is cached at install, so any page's code, and the capture page's speed chart, work
// offline from the first visit. Written by hand (vite.config.ts fills in this build's file
// list); /api is never cached, because an upload must reach the server or stay in the
// IndexedDB queue, never a cache.
const PRECACHE = __PRECACHE_FILES__;
const VERSION = __CACHE_VERSION__;
const SHELL_CACHE = `moladis-shell-${VERSION}`;
const RUNTIME_CACHE = "moladis-runtime"; // hashed /assets/ files not in this build's list (an older tab's)

self.addEventListener("install", (event) => {
  event.waitUntil(
    caches
      .open(SHELL_CACHE)
      .then((cache) => cache.addAll(PRECACHE))
      .then(() => self.skipWaiting()),
  );
});

self.addEventListener("activate", (event) => {
  event.waitUntil(
    caches
      .keys()
      .then((keys) =>
        Promise.all(
          keys
            .filter((key) => key.startsWith("moladis-shell-") && key !== SHELL_CACHE)
            .map((key) => caches.delete(key)),
        ),
      )
      .then(() => self.clients.claim()),
  );
});

self.addEventListener("fetch", (event) => {
  const request = event.request;
  if (request.method !== "GET") return;
  const url = new URL(request.url);
  if (url.origin !== self.location.origin || url.pathname.startsWith("/api/")) return;

  if (request.mode === "navigate") {
    // Network first so a new deploy shows at once; the cached shell when offline (SPA routes).
    event.respondWith(
      fetch(request).catch(() =>
        caches.match("/index.html", { cacheName: SHELL_CACHE }).then((hit) => hit || Response.error()),
      ),
    );
    return;
  }

  event.respondWith(
    caches.match(request).then((hit) => {
      if (hit) return hit;
      return fetch(request).then((response) => {
        // Hashed file names never change content, so they can be kept for good.
        if (response.ok && url.pathname.startsWith("/assets/")) {
          const copy = response.clone();
          caches.open(RUNTIME_CACHE).then((cache) => cache.put(request, copy));
        }
        return response;
      });
    }),
  );
});
