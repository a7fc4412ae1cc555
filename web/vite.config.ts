/// <reference types="vitest/config" />
import { createHash } from "node:crypto";
import { readdirSync, readFileSync, statSync, writeFileSync } from "node:fs";
import { join, relative, resolve } from "node:path";
import { fileURLToPath } from "node:url";
import { brotliCompressSync, constants as zlibConstants, gzipSync } from "node:zlib";
import { defineConfig, type Plugin } from "vite";

const swTemplatePath = fileURLToPath(new URL("./src/sw/service-worker.js", import.meta.url));
const publicDir = fileURLToPath(new URL("./public", import.meta.url));

/** public/ files (manifest, icons, the simulated device's capture) are copied, not bundled. */
function publicFiles(dir = publicDir): string[] {
  return readdirSync(dir, { withFileTypes: true }).flatMap((entry) => {
    const path = join(dir, entry.name);
    return entry.isDirectory() ? publicFiles(path) : [`/${relative(publicDir, path).split("\\").join("/")}`];
  });
}

/** Files the service worker caches on install: every file of the build the app can load,
 * plotly and three.js included, so a page opened for the first time offline still draws its
 * charts (issue 13: the speed chart was blank offline until a chart page had been opened). */
type BundleItem = { type: "chunk" } | { type: "asset" };

function precacheList(bundle: Record<string, BundleItem>): string[] {
  // The simulated device's extra throws (issue 23) are fetched when it is used, not on install:
  // precached they add ~63 kB (brotli) to every cold load; offline it has its first throw.
  const files = ["/", "/index.html", ...publicFiles().filter((f) => !/^\/sim\/demo-capture-\d+\.log$/.test(f))];
  for (const fileName of Object.keys(bundle)) {
    if (fileName.endsWith(".map") || fileName === "sw.js" || fileName.startsWith(".vite/")) continue;
    files.push(`/${fileName}`);
  }
  return files.sort();
}

/** A small hand-written service worker, given the hashed file names of this build. */
function serviceWorker(): Plugin {
  return {
    name: "moladis-service-worker",
    apply: "build",
    generateBundle(_options, bundle) {
      const files = precacheList(bundle as unknown as Record<string, BundleItem>);
      const version = createHash("sha256").update(files.join("\n")).digest("hex").slice(0, 12);
      const source = readFileSync(swTemplatePath, "utf8")
        .replace("__PRECACHE_FILES__", JSON.stringify(files))
        .replace("__CACHE_VERSION__", JSON.stringify(version));
      this.emitFile({ type: "asset", fileName: "sw.js", source });
    },
  };
}

/** Text-like files worth compressing; the PNG icons are compressed already. */
const COMPRESSIBLE = /\.(js|mjs|css|html|svg|json|webmanifest|log|txt)$/;

function filesUnder(dir: string): string[] {
  return readdirSync(dir, { withFileTypes: true }).flatMap((entry) => {
    const path = join(dir, entry.name);
    return entry.isDirectory() ? filesUnder(path) : [path];
  });
}

/** Brotli (quality 11) and gzip (level 9) copies beside each file, written once at build time so
 * the server sends them as they are (server/moladis/app/web.py picks one by Accept-Encoding).
 * A copy is kept only when it is smaller than the file. */
function precompress(): Plugin {
  let outDir = "";
  return {
    name: "moladis-precompress",
    apply: "build",
    configResolved(config) {
      outDir = resolve(config.root, config.build.outDir);
    },
    closeBundle() {
      for (const path of filesUnder(outDir)) {
        if (!COMPRESSIBLE.test(path) || path.includes("/.vite/")) continue;
        const raw = readFileSync(path);
        const br = brotliCompressSync(raw, {
          params: { [zlibConstants.BROTLI_PARAM_QUALITY]: 11, [zlibConstants.BROTLI_PARAM_SIZE_HINT]: statSync(path).size },
        });
        const gz = gzipSync(raw, { level: 9 });
        if (br.length < raw.length) writeFileSync(`${path}.br`, br);
        if (gz.length < raw.length) writeFileSync(`${path}.gz`, gz);
      }
    },
  };
}

export default defineConfig({
  build: {
    outDir: "dist",
    emptyOutDir: true,
    manifest: true, // web/scripts/measure-bundle.ts reads it to size each page's initial JS
    sourcemap: false,
    chunkSizeWarningLimit: 1500, // plotly's cartesian bundle (~1.4 MB raw) is loaded lazily on purpose
    // Brotli at quality 11 (moladis-precompress) takes a few seconds, on purpose, once per build.
    rolldownOptions: { checks: { bundlerTimings: false } },
  },
  plugins: [serviceWorker(), precompress()],
  server: {
    proxy: { "/api": "http://127.0.0.1:8000" },
  },
  test: {
    include: ["src/**/*.test.ts", "tests/**/*.test.ts"],
    environment: "node",
  },
});
