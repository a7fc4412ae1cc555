// History-API router: each page is a lazily imported module, so a page's code (and plotly,
// for the chart pages) loads only when that page opens. The server's SPA fallback and the
// service worker both answer any path with index.html.

export interface Page {
  /** Renders into `root`; returns a cleanup that stops timers, listeners and WebGL. */
  mount(root: HTMLElement, params: Record<string, string>): Promise<() => void> | (() => void);
}

export interface Route {
  pattern: RegExp;
  keys: readonly string[];
  load: () => Promise<Page>;
}

export function route(path: string, load: () => Promise<Page>): Route {
  const keys: string[] = [];
  const source = path.replace(/:([a-z_]+)/g, (_m, key: string) => {
    keys.push(key);
    return "([^/]+)";
  });
  return { pattern: new RegExp(`^${source}/?$`), keys, load };
}

export function matchRoute(
  routes: readonly Route[],
  pathname: string,
): { route: Route; params: Record<string, string> } | null {
  for (const candidate of routes) {
    const match = candidate.pattern.exec(pathname);
    if (!match) continue;
    const params: Record<string, string> = {};
    candidate.keys.forEach((key, i) => {
      params[key] = decodeURIComponent(match[i + 1] ?? "");
    });
    return { route: candidate, params };
  }
  return null;
}

export const APP_NAME = "MOLADIS";

/** "Ana Atleta · MOLADIS": the page's own heading first, so tabs and history entries differ. */
export function pageTitle(heading: string | null | undefined): string {
  const text = (heading ?? "").replace(/\s+/g, " ").trim();
  return text ? `${text} · ${APP_NAME}` : APP_NAME;
}

/** After a page is drawn: its title from its heading, and (after a navigation, not on the first
 * load) keyboard and screen-reader focus on that heading, as a full page load would put it. */
function announcePage(container: HTMLElement, moveFocus: boolean): void {
  const heading = container.querySelector<HTMLElement>("h1");
  document.title = pageTitle(heading?.textContent);
  if (!heading || !moveFocus) return;
  heading.tabIndex = -1; // focusable by script, not a tab stop
  heading.focus({ preventScroll: true });
  window.scrollTo(0, 0);
}

export class Router {
  private cleanup: (() => void) | null = null;
  private generation = 0;
  private rendered = 0;

  constructor(
    private readonly routes: readonly Route[],
    private readonly root: HTMLElement,
    private readonly onNavigate: (pathname: string) => void,
  ) {
    window.addEventListener("popstate", () => void this.render());
    document.addEventListener("click", (event) => {
      const link = (event.target as Element | null)?.closest?.("a[data-link]");
      if (!(link instanceof HTMLAnchorElement)) return;
      if (event.defaultPrevented || event.button !== 0 || event.metaKey || event.ctrlKey) return;
      event.preventDefault();
      this.go(link.pathname + link.search);
    });
  }

  go(path: string, replace = false): void {
    if (replace) history.replaceState(null, "", path);
    else history.pushState(null, "", path);
    void this.render();
  }

  async render(): Promise<void> {
    const generation = ++this.generation;
    this.cleanup?.();
    this.cleanup = null;
    const pathname = location.pathname; // "/" is the landing page (issue 23), no longer the capture page
    const found = matchRoute(this.routes, pathname);
    // Each page gets its own container: a page still loading when the user moves on writes
    // into a detached element, never over the next page.
    const container = document.createElement("div");
    container.className = "page";
    this.root.replaceChildren(container);
    this.onNavigate(pathname);
    const moveFocus = this.rendered++ > 0;
    if (!found) {
      container.innerHTML = `<section class="card"><h1>Page not found</h1><p>No page at ${escapeHtml(pathname)}.</p><p><a href="/capture" data-link>Go to capture</a></p></section>`;
      announcePage(container, moveFocus);
      return;
    }
    let cleanup: () => void;
    try {
      const page = await found.route.load();
      if (generation !== this.generation) return; // another navigation started meanwhile
      cleanup = await page.mount(container, found.params);
    } catch (error) {
      // Say so on the page (offline, server error, a bug) instead of leaving it blank.
      container.innerHTML = `<section class="card"><h1>This page did not load</h1><p class="error" data-role="page-error">${escapeHtml(error instanceof Error ? error.message : String(error))}</p><p><a href="${escapeHtml(location.pathname)}">Try again</a></p></section>`;
      console.error("page failed to load", error);
      announcePage(container, moveFocus);
      return;
    }
    if (generation !== this.generation) {
      cleanup();
      return;
    }
    this.cleanup = cleanup;
    announcePage(container, moveFocus);
  }
}

export function escapeHtml(text: string): string {
  return text.replace(/[&<>"']/g, (c) => `&#${c.charCodeAt(0)};`);
}
