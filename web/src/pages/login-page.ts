import { ApiError, login } from "../api/client";
import type { AppContext } from "../app/context";
import { el, escapeHtml } from "../app/dom";
import type { Page } from "../app/router";
import { logout } from "../app/session";

export function page(ctx: AppContext): Page {
  return {
    mount(root) {
      if (ctx.user) {
        root.innerHTML = `
          <section class="card narrow">
            <h1>Logged in</h1>
            <p>${escapeHtml(ctx.user.full_name || ctx.user.email)} · ${escapeHtml(ctx.user.role)}${ctx.offline ? " · offline" : ""}</p>
            <p><a href="/history" data-link>Your history</a></p>
            <button type="button" data-role="logout">Log out</button>
          </section>`;
        el(root, "logout").addEventListener("click", async () => {
          await logout(ctx.db);
          await ctx.refreshUser();
          ctx.go("/login");
        });
        return () => {};
      }
      root.innerHTML = `
        <section class="card narrow">
          <h1>Log in</h1>
          <form data-role="form" class="stack">
            <label>Email <input name="email" type="email" autocomplete="username" required /></label>
            <label>Password <input name="password" type="password" autocomplete="current-password" required minlength="8" /></label>
            <button type="submit">Log in</button>
            <p class="error" data-role="error" role="alert" hidden></p>
          </form>
          <p class="muted">No device? The <a href="/capture" data-link>capture page</a> has a simulated one and works without logging in.</p>
        </section>`;
      const form = el<HTMLFormElement>(root, "form");
      const error = el(root, "error");
      form.addEventListener("submit", async (event) => {
        event.preventDefault();
        const data = new FormData(form);
        error.hidden = true;
        try {
          await login(String(data.get("email")), String(data.get("password")));
          await ctx.refreshUser();
          ctx.go(ctx.user?.role === "athlete" ? "/history" : "/capture");
        } catch (e) {
          error.hidden = false;
          error.textContent = e instanceof ApiError ? e.message : `Could not reach the server: ${(e as Error).message}`;
        }
      });
      return () => {};
    },
  };
}
