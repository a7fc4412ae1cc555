// The capture page's markup and words; capture-page.ts finds its parts by data-role.
import type { Status } from "../frame-spec";

/** The device states (SPEC §7) as the coach reads them. */
export const STATE_WORDS: Record<Status["state"], string> = {
  idle: "idle — ready to capture",
  stabilising: "hold still… stabilising",
  capturing: "capturing — throw now",
  processing: "processing the throw",
  ready: "throw ready to download",
  transferring: "sending the throw",
  acknowledged: "throw received and freed on the device",
  error: "device error",
};

export const TEMPLATE = `
  <section class="card" data-role="device-panel">
    <h1>Capture</h1>
    <p class="notice" data-role="bt-missing" hidden></p>
    <div class="row">
      <button type="button" data-role="connect">Connect device</button>
      <button type="button" data-role="simulate" class="secondary">Use simulated device</button>
    </div>
    <p data-role="device-line" class="device-line">No device connected.</p>
    <p data-role="device-info" class="muted"></p>
    <dl class="status" data-role="status"></dl>
    <div class="row moladis-only">
      <button type="button" data-role="start-capture">Start capture</button>
      <button type="button" data-role="download" class="secondary" disabled>Download capture</button>
      <button type="button" data-role="disconnect" class="secondary">Disconnect</button>
    </div>
    <p class="error" data-role="error" role="alert" hidden></p>
  </section>
  <section class="card" data-role="transfer" hidden>
    <h2>Transfer <span class="muted" data-role="phase"></span></h2>
    <progress data-role="progress" value="0" max="1"></progress>
    <p data-role="progress-text" class="mono" aria-live="polite"></p>
    <ul data-role="notes" class="notes"></ul>
  </section>
  <section class="card" data-role="throw" hidden>
    <h2>The throw <span class="muted waiting-only">— receiving…</span></h2>
    <div class="peaks">
      <div>Peak hand speed (device) <strong data-role="device-peak">–</strong></div>
      <div>Peak hand speed (server) <strong data-role="server-peak">–</strong></div>
      <a data-role="detail-link" data-link hidden>Open the throw</a>
    </div>
    <div data-role="throw-view"></div>
    <h3>Data quality</h3>
    <ul data-role="flags" class="flags"></ul>
    <div data-role="save">
      <h3>Save</h3>
      <p class="notice" data-role="login-hint" hidden>The throw is kept on this phone. <a href="/login" data-link>Log in</a> to assign it to an athlete and upload it.</p>
      <p class="muted" data-role="athletes-offline" hidden>Offline: the athlete list is the last one seen.</p>
      <form data-role="save-form" class="grid-form">
        <label>Athlete <select name="athlete" data-role="athlete" required></select></label>
        <label>Implement (kg) <input name="implement" data-role="implement" type="number" min="0.5" max="10" step="0.25" value="2" list="implements" required /></label>
        <datalist id="implements"><option value="1"></option><option value="1.5"></option><option value="1.75"></option><option value="2"></option></datalist>
        <label>Measured distance (m) <input name="distance" type="number" min="0" max="120" step="0.01" placeholder="optional" /></label>
        <label class="wide">Notes <textarea name="notes" rows="2" maxlength="5000"></textarea></label>
        <button type="submit" data-role="save-button">Save throw</button>
      </form>
      <p data-role="save-result" role="status"></p>
    </div>
  </section>
  <section class="card" data-role="local-section" hidden>
    <h2>On this phone</h2>
    <ul data-role="local" class="local-throws"></ul>
  </section>`;
