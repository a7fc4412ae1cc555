import type { AppContext } from "../app/context";
import type { Page } from "../app/router";

export function page(_ctx: AppContext): Page {
  return {
    mount(root) {
      root.innerHTML = `<section class="card"><h1>Coming soon</h1></section>`;
      return () => {};
    },
  };
}
