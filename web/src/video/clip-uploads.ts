// The app's one clip uploader, started next to the throws' upload queue (main.ts): it runs
// whenever the queue changes (a throw reached the server), when the phone comes back online,
// and after a new clip is kept.
import { openClipDb } from "../storage/clip-db";
import type { ThrowDb } from "../storage/throw-db";
import type { UploadQueue } from "../storage/upload-queue";
import { ClipUploader } from "./clip-uploader";

let uploader: ClipUploader | null = null;

export function clipUploads(): ClipUploader | null {
  return uploader;
}

export async function startClipUploads(db: ThrowDb, queue: UploadQueue): Promise<ClipUploader> {
  uploader ??= new ClipUploader(await openClipDb(), db);
  const u = uploader;
  queue.subscribe(() => void u.flush());
  window.addEventListener("online", () => void u.flush(true));
  void u.flush();
  return u;
}
