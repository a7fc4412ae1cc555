// The athlete report (a self-contained HTML page from the server) opened in a new tab. It needs
// the login, so it is fetched through the API client and shown from a blob.
import { api, ApiError, detailOf } from "../api/client";

export async function openAthleteReport(athleteId: number): Promise<void> {
  const tab = window.open("", "_blank"); // opened in the click, so no popup blocker stops it
  const { data, error, response } = await api.GET("/api/athletes/{athlete_id}/report", { params: { path: { athlete_id: athleteId } }, parseAs: "text" });
  if (error !== undefined || !response.ok || typeof data !== "string") {
    tab?.close();
    throw new ApiError(response.status, detailOf(error, response.status), error);
  }
  const url = URL.createObjectURL(new Blob([data], { type: "text/html" }));
  if (tab) tab.location.href = url;
  else location.assign(url);
  setTimeout(() => URL.revokeObjectURL(url), 60_000);
}
