// What the coach reads when the wristband fails: plain words with the next step first, the
// technical detail (the protocol's own message) kept apart for a folded "Technical detail".
import { DeviceError } from "./device-error";

export interface CoachMessage {
  /** Plain words and the next step; never a UUID, an op name or a DOMException. */
  words: string;
  /** The original message, for a bug report; "" when the words are the whole story. */
  detail: string;
}

const SAFE = "your throws stay on the wristband.";

/** `afterDrop`: the device was connected and dropped, so the button to press is Reconnect. */
export function coachMessage(error: unknown, afterDrop = false): CoachMessage {
  if (!(error instanceof DeviceError)) {
    // The page's own checks ("choose an athlete") are already in plain words.
    return { words: error instanceof Error ? error.message : String(error), detail: "" };
  }
  const detail = error.message;
  const press = afterDrop ? "press Reconnect" : "press Connect device";
  const words = (() => {
    // A transfer that gave up while the link stayed up: the capture is still held, Download is there.
    if (error.step === "transfer" && error.code === "timeout") return `The wristband stopped sending the throw. Press Download capture to try again; ${SAFE}`;
    if (error.step === "transfer" && error.code === "protocol") return `The throw kept arriving damaged. Move closer and press Download capture to try again; ${SAFE}`;
    switch (error.code) {
      case "bluetooth-unavailable":
        return error.message; // written for the coach (choose-device.ts)
      case "cancelled":
        return "No device chosen. Press Connect device and pick the wristband named MOLADIS-… in the list.";
      case "not-moladis":
        return "That device is not a MOLADIS wristband. Press Connect device and pick the one named MOLADIS-… in the list.";
      case "unsupported":
        return `This wristband's firmware does not offer what this page needs. Update the wristband, then ${press}; ${SAFE}`;
      case "timeout":
        return `The wristband did not answer. Move closer and ${press}; ${SAFE}`;
      case "disconnected":
        return `The wristband is out of reach. Move closer and ${press}; ${SAFE}`;
      case "protocol":
        return `The wristband sent something this page cannot read. Turn the wristband off and on, then ${press}; ${SAFE}`;
      case "gatt-failed":
        if (error.step === "connect" || error.step === "reconnect") return `Could not connect to the wristband. Check it is switched on, move closer and ${press}; ${SAFE}`;
        if (error.step === "command") return `The wristband refused the last request. Try again; if it keeps refusing, turn the wristband off and on and ${press}. ${SAFE[0]!.toUpperCase()}${SAFE.slice(1)}`;
        return `The wristband could not be set up. Turn it off and on, then ${press}; ${SAFE}`;
    }
  })();
  return { words, detail };
}

/** A refused set_time is reported, not fatal: only the capture's date depends on it. */
export const CLOCK_NOT_SET_WORDS =
  "The wristband did not take this phone's clock: throws recorded now may carry a wrong date and time. Capturing works; reconnect later to set the clock.";
