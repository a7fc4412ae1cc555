// Initial JavaScript per page as the server sends it (the build's brotli copies, `.br`, which
// server/moladis/app/web.py serves to any browser that accepts br; gzip beside it), from the
// build's manifest (dist/.vite/manifest.json): the entry chunk plus the page's chunk and
// everything they import statically (what the browser must fetch before the page runs).
// Dynamic imports (plotly) and the service worker's whole precache are listed apart.
//   cd web && npx vite build && npx tsx scripts/measure-bundle.ts
import { existsSync, readFileSync, statSync } from "node:fs";
import { dirname, join, resolve } from "node:path";
import { fileURLToPath } from "node:url";

const DIST = resolve(dirname(fileURLToPath(import.meta.url)), "../dist");

interface ManifestChunk {
  file: string;
  imports?: string[];
  dynamicImports?: string[];
  css?: string[];
}

const manifest = JSON.parse(readFileSync(join(DIST, ".vite/manifest.json"), "utf8")) as Record<string, ManifestChunk>;

function closure(keys: string[]): Set<string> {
  const seen = new Set<string>();
  const visit = (key: string) => {
    if (seen.has(key)) return;
    const chunk = manifest[key];
    if (!chunk) throw new Error(`manifest has no chunk ${key}`);
    seen.add(key);
    for (const dep of chunk.imports ?? []) visit(dep);
  };
  keys.forEach(visit);
  return seen;
}

/** Bytes of the copy the server sends for `encoding` (the file itself when none was built). */
function sentBytes(file: string, encoding: "br" | "gz"): number {
  const path = join(DIST, file);
  return existsSync(`${path}.${encoding}`) ? statSync(`${path}.${encoding}`).size : statSync(path).size;
}

const kb = (bytes: number) => (bytes / 1000).toFixed(1);

const pages = ["capture-page", "login-page", "history-page", "throw-page", "squad-page"];
console.log(`| page | initial JS files | initial JS, brotli (kB) | gzip (kB) | raw (kB) |`);
console.log(`|---|---|---|---|---|`);
for (const page of pages) {
  const keys = closure(["index.html", `src/pages/${page}.ts`]);
  const files = [...keys].map((k) => manifest[k]!.file);
  const sum = (f: (file: string) => number) => files.reduce((total, file) => total + f(file), 0);
  console.log(`| ${page.replace("-page", "")} | ${files.length} | ${kb(sum((f) => sentBytes(f, "br")))} | ${kb(sum((f) => sentBytes(f, "gz")))} | ${kb(sum((f) => statSync(join(DIST, f)).size))} |`);
}
const plotly = Object.values(manifest).find((c) => c.file.includes("plotly"));
if (plotly) {
  const raw = statSync(join(DIST, plotly.file)).size;
  console.log(`\nplotly.js cartesian (on demand where a chart is shown): ${kb(sentBytes(plotly.file, "br"))} kB brotli, ${kb(sentBytes(plotly.file, "gz"))} kB gzip, ${kb(raw)} kB raw`);
}
const sw = readFileSync(join(DIST, "sw.js"), "utf8");
const precache = JSON.parse(/const PRECACHE = (\[[^\]]*\]);/.exec(sw)![1]!) as string[];
const files = precache.filter((f) => f !== "/").map((f) => f.slice(1));
const total = (encoding: "br" | "gz") => files.reduce((sum, f) => sum + sentBytes(f, encoding), 0);
console.log(`service worker precache, ${files.length} files (every chunk, plotly and three.js included): ${kb(total("br"))} kB brotli, ${kb(total("gz"))} kB gzip`);
