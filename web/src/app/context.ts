// What every page gets: the local database, the upload queue, who is logged in, navigation.
import type { UserPublic } from "../api/client";
import type { ThrowDb } from "../storage/throw-db";
import type { UploadQueue } from "../storage/upload-queue";

export interface AppContext {
  db: ThrowDb;
  queue: UploadQueue;
  user: UserPublic | null;
  /** The user came from the cache: the server could not be reached. */
  offline: boolean;
  go(path: string): void;
  /** After a login or logout: reload the user, redraw the navigation. */
  refreshUser(): Promise<void>;
}
