// Who is logged in. The user is cached (IndexedDB) so the capture page knows the coach's
// athletes with no network at the field.
import { api, call, endSession, hasSession, setSession, type AthletePublic, type UserPublic } from "../api/client";
import { kvGet, kvSet, type ThrowDb } from "../storage/throw-db";

export interface SessionState {
  user: UserPublic | null;
  /** True when the user comes from the cache because the server could not be reached. */
  offline: boolean;
}

export async function loadUser(db: ThrowDb): Promise<SessionState> {
  if (!hasSession()) return { user: null, offline: false };
  try {
    const user = await call(api.GET("/api/users/me"));
    await kvSet(db, "user", user);
    return { user, offline: false };
  } catch (error) {
    const status = (error as { status?: number }).status;
    if (status === 401) {
      setSession(null);
      await kvSet(db, "user", null);
      return { user: null, offline: false };
    }
    return { user: (await kvGet<UserPublic | null>(db, "user")) ?? null, offline: true };
  }
}

/** The athletes a throw can be saved for; from the server, else the last list seen. */
export async function loadAthletes(db: ThrowDb): Promise<{ athletes: AthletePublic[]; offline: boolean }> {
  try {
    const athletes = await call(api.GET("/api/athletes"));
    await kvSet(db, "athletes", athletes);
    return { athletes, offline: false };
  } catch {
    return { athletes: (await kvGet<AthletePublic[]>(db, "athletes")) ?? [], offline: true };
  }
}

export async function logout(db: ThrowDb): Promise<void> {
  await endSession();
  await kvSet(db, "user", null);
  await kvSet(db, "athletes", []);
}
