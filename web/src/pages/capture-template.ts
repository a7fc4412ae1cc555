// The capture page's markup and words; the views (capture/*-view.ts) find their parts by data-role.
import type { Status } from "../frame-spec";
import { QUICK_DISTANCE_HTML } from "../capture/quick-distance"; // i23 hook

/** The device states (SPEC §7) as the coach reads them. */
export const STATE_WORDS: Record<Status["state"], string> = {
  idle: "idle — ready to capture",
  stabilising: "hold still… stabilising",
  capturing: "capturing — throw now",
  processing: "processing the throw",
  ready: "throw ready to download",
  transferring: "sending the throw",
  acknowledged: "throw received and freed",  // two lines beside Start capture on a 412 px phone
  error: "device error",
};

// Laid out for one hand at the field (412×915): after a capture the first screen holds the
// peak speed, release angle and height, the 3D view and Save; device details, the transfer's
// numbers, the speed chart and the quality notes fold away or sit below.
export const TEMPLATE = `
  <section class="card device-bar" data-role="device-panel">
    <h1 class="visually-hidden">Capture</h1>
    <details class="notice bt-notice" data-role="bt-missing" hidden>
      <summary>No Web Bluetooth in this browser: the simulated device works</summary>
      <p data-role="bt-text"></p>
      <button type="button" class="secondary" data-role="bt-read">Got it</button>
    </details>
    <div class="row connect-row">
      <button type="button" data-role="connect">Connect device</button>
      <button type="button" data-role="simulate" class="secondary">Use simulated device</button>
    </div>
    <div class="row device-row">
      <p data-role="device-line" class="device-line" aria-live="polite">No device connected.</p>
      <button type="button" data-role="start-capture" class="moladis-only" hidden>Start capture</button>
      <button type="button" data-role="reconnect" hidden>Reconnect</button>
    </div>
    <p class="muted" data-role="previous-server" aria-live="polite"></p>
    <p class="notice" data-role="warning" hidden></p>
    <details class="transfer" data-role="transfer" hidden>
      <summary><span>Transfer</span> <span class="muted" data-role="phase"></span> <progress data-role="progress" value="0" max="1"></progress></summary>
      <p data-role="progress-text" class="mono" aria-live="polite"></p>
      <ul data-role="notes" class="notes"></ul>
    </details>
    <details class="device-details moladis-only" data-role="device-details">
      <summary>Device details</summary>
      <p data-role="device-info" class="muted"></p>
      <dl class="status" data-role="status"></dl>
      <div class="row">
        <button type="button" data-role="download" class="secondary" disabled>Download capture</button>
        <button type="button" data-role="disconnect" class="secondary">Disconnect</button>
      </div>
      <div class="row" data-role="bind-row" hidden>
        <button type="button" data-role="bind-device" class="secondary">Bind this wristband: sign its throws</button>
        <span class="muted" data-role="bind-line" aria-live="polite"></span>
      </div>
    </details>
    <div class="error" data-role="error" role="alert" hidden>
      <p data-role="error-words"></p>
      <details data-role="error-detail"><summary>Technical detail</summary><code data-role="error-code"></code></details>
    </div>
  </section>
  <section class="card result" data-role="throw" hidden>
    <h2 class="visually-hidden">The throw</h2>
    <p class="muted waiting-only" role="status">Receiving the throw…</p>
    <p class="muted" data-role="previous-note"></p>
    <p class="visually-hidden" aria-live="polite" data-role="announce"></p>
    <div class="result-head">
      <div class="peak-block">
        <span class="peak-label">Release speed <span class="visually-hidden">(the hand's peak speed at release, measured at the wrist)</span> <span class="muted" data-role="peak-source"></span></span>
        <strong class="peak-big" data-testid="peak-speed" data-role="peak-speed">–</strong>
        <span class="peak-range" data-role="peak-range"></span>
        <span class="muted range-reason" data-role="range-reason"></span>
      </div>
      <dl class="release-facts">
        <dt>Release angle</dt><dd data-role="release-angle">–</dd>
        <dt>Release height</dt><dd data-role="release-height" title="">–</dd>
      </dl>
      <button type="button" class="secondary unit-toggle" data-role="unit-toggle" aria-label="Speed unit">km/h</button>
    </div>
    <div data-role="throw-view"></div>
    <div data-role="save" class="save">
      <p class="notice" data-role="login-hint" hidden>The throw is kept on this phone. <a href="/login" data-link>Log in</a> to assign it to an athlete and upload it.</p>
      <p class="muted" data-role="athletes-offline" hidden>Offline: the athlete and session lists are the last ones seen.</p>
      <form data-role="save-form" class="grid-form save-form">
        <label>Athlete <select name="athlete" data-role="athlete" required></select></label>
        <label>Session <select name="session" data-role="session"></select></label>
        <label class="wide" data-role="new-session" hidden>New session today: place <input name="new_session_place" maxlength="200" placeholder="optional, e.g. Track 2" /></label>
        <label>Implement (kg) <input name="implement" data-role="implement" type="number" min="0.5" max="10" step="0.25" value="2" list="implements" required /></label>
        <datalist id="implements"><option value="1"></option><option value="1.5"></option><option value="1.75"></option><option value="2"></option></datalist>
        <label>Distance (m) <input name="distance" type="number" min="0" max="120" step="0.01" placeholder="optional" /></label>
        <details class="wide"><summary>Notes</summary><textarea name="notes" rows="2" maxlength="5000" aria-label="Notes"></textarea></details>
        <div class="row wide save-buttons">
          <button type="submit" data-role="save-button">Save</button>
          <button type="submit" data-role="save-next" class="secondary" value="next">Save &amp; next</button>
        </div>
      </form>
      <p data-role="save-result" role="status"></p>
    </div>
    <a data-role="detail-link" data-link hidden>Open the throw</a>
    <div data-role="chart-host"></div>
    <h3>Data quality</h3>
    <ul data-role="flags" class="flags"></ul>
  </section>
  ${QUICK_DISTANCE_HTML /* i23 hook: distances after the throw (capture/quick-distance.ts) */}
  <section class="card" data-role="local-section" hidden>
    <h2>On this phone</h2>
    <ul data-role="local" class="local-throws"></ul>
  </section>`;
