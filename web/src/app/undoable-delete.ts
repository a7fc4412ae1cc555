// Delete with undo: the delete is held for a few seconds with an Undo button, then sent. Leaving
// the page sends it at once. Nothing is lost if the tab closes first: the throw simply stays
// (the server never saw the delete), which is the safe way round.
export const UNDO_WINDOW_MS = 8000;

export type DeleteOutcome = "deleted" | "undone";

export class PendingDelete {
  private timer: ReturnType<typeof setTimeout> | null = null;
  private settled = false;
  private resolveOutcome!: (outcome: DeleteOutcome) => void;
  private rejectOutcome!: (error: unknown) => void;
  /** "deleted" once the server has deleted it, "undone" after Undo; rejects if the delete failed. */
  readonly outcome: Promise<DeleteOutcome>;

  constructor(
    private readonly send: () => Promise<void>,
    readonly window_ms = UNDO_WINDOW_MS,
  ) {
    this.outcome = new Promise((resolve, reject) => {
      this.resolveOutcome = resolve;
      this.rejectOutcome = reject;
    });
    this.timer = setTimeout(() => void this.flush(), window_ms);
  }

  get pending(): boolean {
    return !this.settled;
  }

  undo(): boolean {
    if (this.settled) return false;
    this.settled = true;
    if (this.timer) clearTimeout(this.timer);
    this.resolveOutcome("undone");
    return true;
  }

  /** Sends the delete now (the window ran out, or the page is being left). */
  async flush(): Promise<void> {
    if (this.settled) return;
    this.settled = true;
    if (this.timer) clearTimeout(this.timer);
    try {
      await this.send();
      this.resolveOutcome("deleted");
    } catch (error) {
      this.rejectOutcome(error);
    }
  }
}
