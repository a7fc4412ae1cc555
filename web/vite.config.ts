/// <reference types="vitest/config" />
import { createHash } from "node:crypto";
import { readdirSync, readFileSync } from "node:fs";
import { join, relative } from "node:path";
import { fileURLToPath } from "node:url";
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

/** Files the service worker caches on install: everything but chunks that pull in plotly
 * (about 1.4 MB; cached at run time the first time a chart page opens). */
type BundleItem = { type: "chunk"; moduleIds: string[] } | { type: "asset" };

function precacheList(bundle: Record<string, BundleItem>): string[] {
  const files = ["/", "/index.html", ...publicFiles()];
  for (const [fileName, item] of Object.entries(bundle)) {
    if (fileName.endsWith(".map") || fileName === "sw.js" || fileName.startsWith(".vite/")) continue;
    if (item.type === "chunk" && item.moduleIds.some((id) => id.includes("plotly.js-dist-min"))) continue;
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

export default defineConfig({
  build: {
    outDir: "dist",
    emptyOutDir: true,
    manifest: true, // web/scripts/measure-bundle.ts reads it to size each page's initial JS
    sourcemap: false,
    chunkSizeWarningLimit: 5000, // plotly is big and loaded lazily on purpose
  },
  plugins: [serviceWorker()],
  server: {
    proxy: { "/api": "http://127.0.0.1:8000" },
  },
  test: {
    include: ["src/**/*.test.ts", "tests/**/*.test.ts"],
    environment: "node",
  },
});
