// A pulled throw's UUID comes from the capture itself, not from a random draw: when the ACK is
// lost (the wristband went out of range between the phone storing the throw and the ACK
// arriving) the wristband keeps the capture and sends it again, and the same capture must be
// the same throw on the phone and on the server (uploads are idempotent by UUID).
import type { Session } from "../frame-spec";

/** SHA-256 of the capture's identity (device, capture id, CRC-32 of the stream, start time),
 * written as a UUID (version 8: "custom", RFC 9562). */
export async function captureThrowId(session: Session): Promise<string> {
  const h = session.header;
  const key = `moladis-capture:${h.device_id}:${h.capture_id}:${session.end.crc32}:${h.start_unix_ms}`;
  const digest = new Uint8Array(await crypto.subtle.digest("SHA-256", new TextEncoder().encode(key)));
  const b = digest.slice(0, 16);
  b[6] = (b[6]! & 0x0f) | 0x80; // version 8
  b[8] = (b[8]! & 0x3f) | 0x80; // RFC 9562 variant
  const hex = Array.from(b, (x) => x.toString(16).padStart(2, "0")).join("");
  return `${hex.slice(0, 8)}-${hex.slice(8, 12)}-${hex.slice(12, 16)}-${hex.slice(16, 20)}-${hex.slice(20)}`;
}
