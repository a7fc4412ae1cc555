// Issue 23 point 8: an accessibility engine (axe-core, pinned in web/package.json) run on every
// page of the app, drawn as a user meets it (charts drawn, a throw on the capture screen), at a
// phone and a desktop viewport. Any serious or critical violation fails the test; every
// violation found (any impact) is printed, so the minor ones are seen too.
import { readFileSync } from "node:fs";
import { createRequire } from "node:module";
import type { Page } from "playwright-core";
import { login } from "./lib/browser";
import { AssertionError, waitFor } from "./lib/harness";
import { simulatedCapture } from "./specs-coach";
import { withBrowser, type World } from "./specs";

const require = createRequire(import.meta.url);
const AXE_SOURCE = readFileSync(require.resolve("axe-core/axe.min.js"), "utf8");

/** A phone (412 x 915, a common Android size) and a laptop. */
export const A11Y_VIEWPORTS = { phone: { width: 412, height: 915 }, desktop: { width: 1280, height: 900 } } as const;

/** What fails the test. target-size (WCAG 2.2 AA, 24 px) is in the wcag22aa tag. */
const FAILING_IMPACTS = new Set(["serious", "critical"]);
const AXE_TAGS = ["wcag2a", "wcag2aa", "wcag21a", "wcag21aa", "wcag22aa", "best-practice"];

interface AxeNode { target: string[]; failureSummary?: string; html: string }
interface AxeViolation { id: string; impact: string | null; help: string; nodes: AxeNode[] }

export interface PageAudit { page: string; violations: AxeViolation[] }

/** Runs axe-core on the page as it is now. Evaluated through the DevTools protocol, so the app's
 * Content-Security-Policy (no inline scripts) does not stop it. */
export async function axeAudit(page: Page, name: string): Promise<PageAudit> {
  const loaded = await page.evaluate("typeof window.axe === 'object'");
  if (!loaded) await page.evaluate(`${AXE_SOURCE}\n;true`);
  const violations = (await page.evaluate(
    async (tags) => {
      // axe is injected above; its result is plain data
      const r = await (window as unknown as { axe: { run: (c: Document, o: unknown) => Promise<{ violations: unknown[] }> } }).axe.run(document, { runOnly: { type: "tag", values: tags }, resultTypes: ["violations"] });
      return r.violations;
    },
    AXE_TAGS,
  )) as AxeViolation[];
  return { page: name, violations };
}

/** One line per violation and one indented line per element (its selector and why). */
export function describeAudit(audit: PageAudit): string {
  if (audit.violations.length === 0) return `    ${audit.page}: no violations`;
  const lines = [`    ${audit.page}: ${audit.violations.length} rule(s) violated`];
  for (const v of audit.violations) {
    lines.push(`      [${v.impact ?? "?"}] ${v.id}: ${v.help} (${v.nodes.length} element(s))`);
    for (const n of v.nodes.slice(0, 4)) lines.push(`        ${n.target.join(" ")} — ${(n.failureSummary ?? "").replace(/\s+/g, " ").slice(0, 220)}`);
  }
  return lines.join("\n");
}

export function failingViolations(audit: PageAudit): AxeViolation[] {
  return audit.violations.filter((v) => FAILING_IMPACTS.has(v.impact ?? ""));
}

/** The plotly charts inside `selector` have drawn their axes (or there is no chart there). */
async function chartsDrawn(page: Page, selector: string): Promise<void> {
  await waitFor(`the charts in ${selector} drawn`, () =>
    page.evaluate((sel) => {
      const plots = [...document.querySelectorAll(`${sel} .js-plotly-plot`)];
      return plots.length > 0 && plots.every((p) => p.querySelector(".main-svg .xtick"));
    }, selector), 30_000);
}

async function settled(page: Page): Promise<void> {
  await page.waitForLoadState("networkidle", { timeout: 15_000 }).catch(() => {});
  await page.waitForTimeout(300); // transitions (fade-ins change colours axe measures)
}

/** Every page of the app as the coach and the athlete meet them, audited in order. */
async function auditEveryPage(w: World, page: Page, viewport: string): Promise<PageAudit[]> {
  const audits: PageAudit[] = [];
  const audit = async (name: string) => {
    await settled(page);
    const a = await axeAudit(page, `${name} (${viewport})`);
    console.log(`\n${describeAudit(a)}`);
    audits.push(a);
  };
  const base = w.server.base;
  await page.goto(`${base}/`);
  await page.waitForSelector("[data-role=landing]");
  await audit("landing");
  await page.goto(`${base}/login`);
  await page.waitForSelector("input[name=email]");
  await audit("login");

  await login(page, base, w.coach.email, w.coach.password);
  await page.goto(`${base}/capture`);
  await page.waitForSelector("[data-role=simulate]");
  await audit("capture, no device");
  await simulatedCapture(page);
  await chartsDrawn(page, "[data-role=throw]").catch(() => {});
  await audit("capture, a throw on screen");

  await page.goto(`${base}/history/${w.ana.id}`);
  await page.waitForSelector("[data-role=athlete-name]");
  await chartsDrawn(page, "main");
  await audit("history (coach)");
  await page.goto(`${base}/throws/${w.anaThrowId}`);
  await chartsDrawn(page, "main");
  await audit("throw");
  await page.goto(`${base}/throws/${w.anaThrowId}?compare=${w.anaThrowId2}`);
  await page.waitForSelector("[data-role=differences]");
  await chartsDrawn(page, "main");
  await audit("throw compared with another");
  const thrown = await w.coachApi.get<{ session_id: number | null }>(`/api/throws/${w.anaThrowId}`);
  let sessionId = thrown.session_id;
  if (sessionId === null) {
    const s = await w.coachApi.post<{ id: number }>("/api/sessions", { squad_id: w.squadId, date: new Date().toISOString().slice(0, 10), place: "A11y field" });
    sessionId = s.id;
  }
  await page.goto(`${base}/sessions/${sessionId}`);
  await page.waitForSelector("[data-role=session-table]");
  await audit("session");
  await page.goto(`${base}/live`);
  await page.waitForSelector("[data-role=add-wristband]");
  await audit("live (no wristband yet)");
  await page.goto(`${base}/squad`);
  await page.waitForSelector("[data-role=board] tr[data-athlete-id]");
  await chartsDrawn(page, "main").catch(() => {});
  await audit("squad");
  await page.goto(`${base}/api/athletes/${w.ana.id}/report`);
  await page.waitForSelector("h1");
  await audit("athlete report");

  await page.context().clearCookies(); // logged out: the login form again
  await login(page, base, w.ana.email, w.ana.password);
  await page.goto(`${base}/history`);
  await page.waitForSelector("[data-role=athlete-name]");
  await chartsDrawn(page, "main");
  await audit("history (athlete)");
  return audits;
}

function assertClean(audits: PageAudit[]): void {
  const failing = audits.map((a) => ({ page: a.page, v: failingViolations(a) })).filter((x) => x.v.length > 0);
  if (failing.length > 0) {
    throw new AssertionError(`expected 0 serious/critical axe violations on every page, got: ${failing.map((f) => `${f.page}: ${f.v.map((v) => `${v.id} x${v.nodes.length}`).join(", ")}`).join("; ")}`);
  }
}

export function a11ySpecs(w: World): [string, () => Promise<void>][] {
  return (Object.entries(A11Y_VIEWPORTS) as [string, { width: number; height: number }][]).map(([name, viewport]) => [
    `accessibility: axe-core on every page, 0 serious or critical violations (${name} ${viewport.width}x${viewport.height})`,
    () => withBrowser(`i23-axe-${name}`, async ({ page }) => assertClean(await auditEveryPage(w, page, name)), {
      viewport,
      // the coach's cookie cleared before the athlete logs in: the app's who-am-I call answers 401 once
      allowErrors: (e) => /status of 401 \(Unauthorized\) @ \S+\/login$/.test(e),
    }),
  ]);
}
