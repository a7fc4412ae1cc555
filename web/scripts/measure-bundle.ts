// Initial JavaScript per page, gzipped, from the build's manifest (dist/.vite/manifest.json):
// the entry chunk plus the page's chunk and everything they import statically (what the
// browser must fetch before the page runs). Dynamic imports (plotly) are listed apart.
//   cd web && npx vite build && npx tsx scripts/measure-bundle.ts
import { readFileSync } from "node:fs";
import { dirname, join, resolve } from "node:path";
import { fileURLToPath } from "node:url";
import { gzipSync } from "node:zlib";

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

function gzipKb(file: string): number {
  return gzipSync(readFileSync(join(DIST, file)), { level: 9 }).length / 1024;
}

const pages = ["capture-page", "login-page", "history-page", "throw-page", "squad-page"];
console.log(`| page | initial JS files | initial JS gzipped (KB) |`);
console.log(`|---|---|---|`);
for (const page of pages) {
  const keys = closure(["index.html", `src/pages/${page}.ts`]);
  const files = [...keys].map((k) => manifest[k]!.file);
  const total = files.reduce((sum, f) => sum + gzipKb(f), 0);
  console.log(`| ${page.replace("-page", "")} | ${files.length} | ${total.toFixed(1)} |`);
}
const plotly = Object.values(manifest).find((c) => c.file.includes("plotly.min"));
if (plotly) console.log(`\nplotly.js (loaded on demand where a chart is shown): ${gzipKb(plotly.file).toFixed(1)} KB gzipped`);
