// The coach's words: a next step in every message, no protocol words, the detail kept apart.
import { expect, it } from "vitest";
import { isDesktopLinux, LINUX_BLUETOOTH_MESSAGE, LINUX_FLAG_URL, noBluetoothMessage, NO_BLUETOOTH_MESSAGE } from "./choose-device";
import { coachMessage } from "./coach-words";
import { DeviceError, type DeviceErrorCode, type DeviceStep } from "./device-error";

const PROTOCOL_WORDS = /GATT|UUID|characteristic|DOMException|NotFoundError|NetworkError|set_time|start_transfer|0x/i;
const NEXT_STEP = /press|move|turn|try|update|pick/i;

it("a transfer that gave up points at Download capture, not at Connect (the link is up)", () => {
  const m = coachMessage(new DeviceError("timeout", "the device did not send notifications 4 after 10 requests", { step: "transfer" }));
  expect(m.words).toBe("The wristband stopped sending the throw. Press Download capture to try again; your throws stay on the wristband.");
});

const cases: [DeviceErrorCode, DeviceStep, string][] = [
  ["gatt-failed", "connect", "could not connect to MOLADIS-e5f6: Unknown error when connecting to the device."],
  ["unsupported", "discover", "finding the status characteristic 4d4f4c41-0004-4a8e-9c1b-2f5d3e7a6b10: No Characteristics matching UUID"],
  ["gatt-failed", "read-status", "reading the status: GATT operation failed for unknown reason."],
  ["timeout", "discover", "finding the MOLADIS service on MOLADIS-e5f6: no answer after 5000 ms"],
  ["gatt-failed", "subscribe", "subscribing to data notifications: GATT operation failed"],
  ["gatt-failed", "command", "start_capture was not accepted: GATT operation failed"],
  ["disconnected", "reconnect", "4 reconnection attempts failed"],
  ["protocol", "read-status", "the status did not decode: bad_length at 0"],
  ["timeout", "transfer", "the device did not send notifications 4 after 10 requests"],
  ["protocol", "transfer", "gave up after 2 restarts: the capture failed its integrity check (crc_mismatch at byte 120)"],
  ["not-moladis", "discover", "Heart Rate Strap has neither the MOLADIS service nor the thesis device's service."],
];

it.each(cases)("%s at %s: plain words with a next step, the protocol's message as detail", (code, step, message) => {
  const m = coachMessage(new DeviceError(code, message, { step }));
  expect(m.words).not.toMatch(PROTOCOL_WORDS);
  expect(m.words).toMatch(NEXT_STEP);
  expect(m.detail).toBe(message);
});

it("after a drop the button to press is Reconnect, and the throws are said to be safe", () => {
  const m = coachMessage(new DeviceError("timeout", "x", { step: "reconnect" }), true);
  expect(m.words).toBe("The wristband did not answer. Move closer and press Reconnect; your throws stay on the wristband.");
});

it("the page's own errors pass through unchanged, with no detail", () => {
  expect(coachMessage(new Error("choose an athlete"))).toEqual({ words: "choose an athlete", detail: "" });
});

it("desktop Linux is told the flag; Android, ChromeOS and the rest the browsers to use", () => {
  const linux = "Mozilla/5.0 (X11; Linux x86_64) AppleWebKit/537.36 (KHTML, like Gecko) Chrome/156.0.0.0 Safari/537.36";
  const android = "Mozilla/5.0 (Linux; Android 14; Pixel 8) AppleWebKit/537.36 (KHTML, like Gecko) Chrome/156.0.0.0 Mobile Safari/537.36";
  const chromeos = "Mozilla/5.0 (X11; CrOS x86_64 15633.69.0) AppleWebKit/537.36 (KHTML, like Gecko) Chrome/156.0.0.0 Safari/537.36";
  expect(isDesktopLinux(linux)).toBe(true);
  expect(isDesktopLinux(android)).toBe(false);
  expect(isDesktopLinux(chromeos)).toBe(false);
  expect(noBluetoothMessage(linux)).toBe(LINUX_BLUETOOTH_MESSAGE);
  expect(LINUX_BLUETOOTH_MESSAGE).toContain(LINUX_FLAG_URL);
  expect(noBluetoothMessage(android)).toBe(NO_BLUETOOTH_MESSAGE);
  expect(NO_BLUETOOTH_MESSAGE).not.toMatch(/macOS, Linux/); // Linux is not listed as working as it comes
});
