import "./styles.css";
import "./app/shell.css";
import type { AppContext } from "./app/context";
import { route, Router, type Page } from "./app/router";
import { mountOfflineBanner } from "./app/offline-banner";
import { loadUser } from "./app/session";
import { api, call } from "./api/client";
import { openThrowDb } from "./storage/throw-db";
import { UploadQueue } from "./storage/upload-queue";
import { uploadThrow } from "./storage/uploader";
import { mountHeldPrompt } from "./app/held-prompt";

/** Pages that draw a plotly chart. plotly (1.4 MB of script to fetch, parse and run) is started
 * as soon as such a page is known, alongside the page's own chunk and API calls, instead of
 * after them: on a cold load of the history page that is most of the time to the first chart. */
const CHART_PAGES = /^\/(history|throws|squad)(\/|$)/;

function warmCharts(pathname: string): void {
  if (CHART_PAGES.test(pathname)) void import("./charts/plotly-loader").then((m) => m.loadPlotly()).catch(() => {});
}

async function start(): Promise<void> {
  warmCharts(location.pathname);
  const root = document.getElementById("app")!;
  const nav = document.getElementById("nav")!;
  const badge = document.getElementById("queue-badge") as HTMLAnchorElement;
  const offlineBanner = mountOfflineBanner(document.querySelector<HTMLElement>("header.topbar")!);
  const db = await openThrowDb();
  // Throws carry the login they were saved under; one saved under another is held and the
  // badge asks who it goes to (issue 24, row 2).
  const queue = new UploadQueue(db, uploadThrow, {
    account: () => (ctx.user ? { id: ctx.user.id, email: ctx.user.email } : null),
  });

  const ctx: AppContext = {
    db,
    queue,
    user: null,
    offline: false,
    go: (path) => router.go(path),
    refreshUser: async () => {
      const state = await loadUser(db);
      ctx.user = state.user;
      ctx.offline = state.offline;
      squadShared = false;
      if (state.user?.role === "athlete" && !state.offline) {
        try {
          const squads = await call(api.GET("/api/squads"));
          squadShared = squads.some((s) => s.athletes_see_leaderboard);
        } catch {
          squadShared = false;
        }
      }
      offlineBanner.update(state.offline);
      renderNav(location.pathname);
      if (state.user && !state.offline) void queue.loggedIn();
    },
  };

  const withCtx = (load: () => Promise<{ page(ctx: AppContext): Page }>) => async () => (await load()).page(ctx);
  const routes = [
    route("/", withCtx(() => import("./pages/landing-page"))),
    route("/capture", withCtx(() => import("./pages/capture-page"))),
    route("/live", withCtx(() => import("./pages/live/live-page"))), // issue 20: several wristbands at once
    route("/login", withCtx(() => import("./pages/login-page"))),
    route("/history", withCtx(() => import("./pages/history-page"))),
    route("/history/:athlete_id", withCtx(() => import("./pages/history-page"))),
    route("/throws/:throw_id", withCtx(() => import("./pages/throw-page"))),
    route("/squad", withCtx(() => import("./pages/squad-page"))),
    route("/sessions/:session_id", withCtx(() => import("./pages/session-page"))),
  ];

  let squadShared = false;
  function renderNav(pathname: string): void {
    const links: [string, string][] = [["/capture", "Capture"]];
    if (ctx.user) links.push(["/live", "Live"]); // issue 20: coaches' several wristbands, an athlete's own
    if (ctx.user) links.push(["/history", "History"]);
    // An athlete sees "Squad" only when their coach shares the leaderboard (it led to "not shared").
    if (ctx.user && (ctx.user.role !== "athlete" || squadShared)) links.push(["/squad", "Squad"]);
    links.push(ctx.user ? ["/login", ctx.user.email] : ["/login", "Log in"]);
    nav.replaceChildren(
      ...links.map(([href, text]) => {
        const a = document.createElement("a");
        a.href = href;
        a.dataset.link = "";
        a.textContent = text;
        if (pathname === href || (href !== "/capture" && pathname.startsWith(href))) a.setAttribute("aria-current", "page");
        return a;
      }),
    );
  }

  const router = new Router(routes, root, (pathname) => {
    warmCharts(pathname);
    renderNav(pathname);
  });

  queue.subscribe((state) => {
    const parts: string[] = [];
    if (state.pending > 0) parts.push(`${state.pending} ${state.pending === 1 ? "throw" : "throws"} waiting to upload`);
    if (state.needsLogin && state.pending > 0) parts.push("log in to upload");
    if (state.rejected > 0) parts.push(`${state.rejected} refused by the server`);
    if (state.held > 0) parts.push(`${state.held} saved as ${state.heldFor.join(", ")}: choose where to send`);
    badge.hidden = parts.length === 0;
    badge.textContent = parts.join(" · ");
    badge.dataset.pending = String(state.pending);
    badge.href = state.needsLogin ? "/login" : "/capture";
  });
  // Held throws: an in-page prompt with both logins named on its buttons (app/held-prompt.ts).
  const heldHost = document.createElement("aside");
  heldHost.className = "held-host";
  heldHost.setAttribute("aria-label", "Throws saved under another login");
  root.insertAdjacentElement("beforebegin", heldHost);
  const heldPrompt = mountHeldPrompt(heldHost, queue, () => (ctx.user ? { id: ctx.user.id, email: ctx.user.email } : null));
  badge.addEventListener("click", (event) => {
    const state = queue.getState();
    if (state.held === 0 || !ctx.user) return;
    event.preventDefault();
    heldPrompt.open();
  });
  window.addEventListener("online", () => void queue.flush({ ignoreBackoff: true }));
  document.addEventListener("visibilitychange", () => {
    if (document.visibilityState === "visible") void queue.flush();
  });

  void import("./video/clip-uploads").then((m) => m.startClipUploads(db, queue)); // issue 21: clips follow their throws

  await ctx.refreshUser();
  await queue.refresh();
  void queue.flush({ ignoreBackoff: true });
  await router.render();

  if ("serviceWorker" in navigator && import.meta.env.PROD) {
    navigator.serviceWorker.register("/sw.js").catch((error: unknown) => {
      console.warn("service worker not registered; the app will not work offline", error);
    });
  }
}

void start();
