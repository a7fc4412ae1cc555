// The coach's clean-up of a throw list (issue 23): show only simulated (or only real) throws,
// tick them, delete the ticked ones in one request. Throws saved from the simulated device before
// the server could tell (migration 0007 cannot know them) are found by date and speed, and go the
// same way. The list's rows are `li[data-throw-id]` with a checkbox and `data-simulated`.
import { api, call } from "../api/client";

export type ShowWhich = "" | "real" | "simulated";

export const CLEANUP_HTML = `
  <div class="row cleanup" data-role="cleanup">
    <label>Show <select data-role="show">
      <option value="">all throws</option><option value="real">real throws only</option><option value="simulated">simulated only</option>
    </select></label>
    <button type="button" class="secondary" data-role="tick-all">Tick all shown</button>
    <button type="button" class="secondary danger" data-role="delete-ticked" disabled>Delete the ticked throws</button>
  </div>
  <p data-role="cleanup-result" role="status" class="muted"></p>`;

/** Which rows a choice shows. */
export function rowShown(simulated: boolean, show: ShowWhich): boolean {
  return show === "" || (show === "simulated") === simulated;
}

export function mountCleanup(host: HTMLElement, list: HTMLElement, afterDelete: () => void): void {
  const show = host.querySelector<HTMLSelectElement>("[data-role=show]")!;
  const del = host.querySelector<HTMLButtonElement>("[data-role=delete-ticked]")!;
  const result = host.querySelector<HTMLElement>("[data-role=cleanup-result]")!;
  const rows = () => [...list.querySelectorAll<HTMLLIElement>("li[data-throw-id]")];
  const ticked = () => [...list.querySelectorAll<HTMLInputElement>("li[data-throw-id]:not([hidden]) input[type=checkbox]:checked")];
  const update = () => {
    const n = ticked().length;
    del.disabled = n === 0;
    del.textContent = n ? `Delete the ${n} ticked ${n === 1 ? "throw" : "throws"}` : "Delete the ticked throws";
  };
  show.addEventListener("change", () => {
    for (const li of rows()) {
      li.hidden = !rowShown(li.dataset.simulated === "true", show.value as ShowWhich);
      if (li.hidden) li.querySelector<HTMLInputElement>("input[type=checkbox]")!.checked = false;
    }
    update();
  });
  host.querySelector("[data-role=tick-all]")!.addEventListener("click", () => {
    for (const li of rows()) if (!li.hidden) li.querySelector<HTMLInputElement>("input[type=checkbox]")!.checked = true;
    list.dispatchEvent(new Event("change", { bubbles: true }));
    update();
  });
  list.addEventListener("change", update);
  del.addEventListener("click", () => {
    const ids = ticked().map((i) => i.value);
    if (ids.length === 0 || !confirm(`Delete ${ids.length} ${ids.length === 1 ? "throw" : "throws"} for good? Their captures are deleted from the server too.`)) return;
    del.disabled = true;
    call(api.POST("/api/throws/bulk-delete", { body: { throw_ids: ids } }))
      .then(({ deleted }) => {
        result.textContent = `Deleted ${deleted} ${deleted === 1 ? "throw" : "throws"}.`;
        afterDelete();
      })
      .catch((error: unknown) => {
        result.textContent = `Nothing deleted: ${(error as Error).message}`;
        update();
      });
  });
}
