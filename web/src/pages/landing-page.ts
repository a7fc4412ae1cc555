// The front door (issue 23): what MOLADIS is, how to start, the demo logins on a demo install;
// a logged-in coach is sent on to capture and an athlete to their history.
import { api, call } from "../api/client";
import type { AppContext } from "../app/context";
import { escapeHtml } from "../app/dom";
import type { Page } from "../app/router";

export function page(ctx: AppContext): Page {
  return {
    async mount(root) {
      if (ctx.user) {
        history.replaceState(null, "", ctx.user.role === "athlete" ? "/history" : "/capture"); // "/" is not a page to go back to
        ctx.go(location.pathname);
        return () => {};
      }
      root.innerHTML = `
        <section class="card narrow landing" data-role="landing">
          <h1>MOLADIS</h1>
          <p class="lead">A wristband for discus throwers. It records each throw; this page shows the path of the hand in 3D and the release speed seconds later, and keeps every throw for the athlete and the coach.</p>
          <ol class="steps">
            <li><strong>Coach at the field:</strong> log in, connect the wristband on the capture page (Chrome on a phone or laptop), tap Start, throw, save to the athlete.</li>
            <li><strong>Athlete:</strong> log in on any device to see your own throws, your best release speed per implement and your trend.</li>
            <li><strong>No wristband?</strong> The capture page has a simulated one; its throws are marked simulated and never count.</li>
          </ol>
          <p class="row"><a class="button" href="/login" data-link>Log in</a> <a class="button secondary" href="/capture" data-link>Try the capture page</a></p>
          <div data-role="demo-logins" hidden>
            <h2>Demo logins</h2>
            <p class="muted">This is a demo install: its squad, athletes and throws are made up.</p>
            <ul data-role="demo-list"></ul>
          </div>
        </section>`;
      try {
        const { logins } = await call(api.GET("/api/demo/logins"));
        if (logins.length) {
          root.querySelector<HTMLElement>("[data-role=demo-logins]")!.hidden = false;
          root.querySelector<HTMLElement>("[data-role=demo-list]")!.innerHTML = logins
            .map((l) => `<li data-role="demo-login" data-email="${escapeHtml(l.email)}">${l.role === "athlete" ? "Athlete" : "Coach"}: <code>${escapeHtml(l.email)}</code> / <code>${escapeHtml(l.password)}</code></li>`)
            .join("");
        }
      } catch {
        // offline or an older server: the page works without the demo list
      }
      return () => {};
    },
  };
}
