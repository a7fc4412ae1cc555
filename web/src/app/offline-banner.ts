// A banner under the top bar while the phone is offline (or the server cannot be reached),
// saying what still works: everything the service worker cached at install and IndexedDB hold.
export const OFFLINE_TEXT =
  "Offline: capturing (device or simulated), the 3D path and speed chart, and saving throws on this phone all work; " +
  "saved throws upload by themselves when the network is back. History, throw and squad pages need the server.";

const SERVER_RECHECK_MS = 10_000;

export interface OfflineBanner {
  /** `serverUnreachable`: the last API call failed even though the browser says it is online. */
  update(serverUnreachable?: boolean): void;
}

export function mountOfflineBanner(after: HTMLElement): OfflineBanner {
  const banner = document.createElement("p");
  banner.className = "offline-banner";
  banner.dataset.role = "offline-banner";
  banner.setAttribute("role", "status"); // read out when it appears, without taking focus
  banner.textContent = OFFLINE_TEXT;
  banner.hidden = true;
  after.insertAdjacentElement("afterend", banner);
  let unreachable = false;
  let recheck: ReturnType<typeof setTimeout> | null = null;
  const update = (serverUnreachable?: boolean) => {
    if (serverUnreachable !== undefined) unreachable = serverUnreachable;
    banner.hidden = navigator.onLine && !unreachable;
    // The browser fires "online" for its own network only; a server that was down is asked
    // again now and then, so the banner goes once it answers.
    if (recheck !== null) clearTimeout(recheck);
    recheck = unreachable && navigator.onLine ? setTimeout(() => void askServer(), SERVER_RECHECK_MS) : null;
  };
  const askServer = async () => {
    const answered = await fetch("/api/health", { cache: "no-store" }).then((r) => r.ok, () => false);
    update(!answered);
  };
  window.addEventListener("online", () => update(false));
  window.addEventListener("offline", () => update());
  update();
  return { update };
}
