// Tests only: a server call on a half-open connection, which only its signal can end.
export function neverAnswered(signal: AbortSignal | undefined): Promise<never> {
  return new Promise((_, reject) => signal?.addEventListener("abort", () => reject(signal.reason as Error)));
}
