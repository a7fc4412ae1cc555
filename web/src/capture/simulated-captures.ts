// The simulated device's captures: four devsim recordings (web/scripts/make-demo-capture.sh)
// that differ in speed, release angle and clipping, so two simulated throws never read the same.
// Each carries SPEC 4.1's reserved device_id, and the server stores their throws as simulated.

export const SIMULATED_LOG_URLS = ["/sim/demo-capture.log", "/sim/demo-capture-2.log", "/sim/demo-capture-3.log", "/sim/demo-capture-4.log"] as const;

/** The first capture is required (it is precached, so it works offline); the others are
 * fetched when the simulated device connects and left out if they cannot be (offline). */
export async function loadSimulatedLogs(fetchFn: typeof fetch = fetch): Promise<Uint8Array[]> {
  const one = async (url: string) => {
    const response = await fetchFn(url);
    if (!response.ok) throw new Error(`the bundled capture ${url} did not load: HTTP ${response.status}`);
    return new Uint8Array(await response.arrayBuffer());
  };
  const [first, ...rest] = SIMULATED_LOG_URLS;
  const logs = await Promise.all([one(first), ...rest.map((url) => one(url).catch(() => null))]);
  return logs.filter((l) => l !== null) as Uint8Array[];
}
