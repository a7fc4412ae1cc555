"""A self-contained HTML report per athlete: plotly.js inlined once, no network needed."""

from __future__ import annotations

import base64
import hashlib
import html
import re

from collections.abc import Mapping

import plotly.io as pio

from moladis.app import figures, schemas


INTERVAL_SHOWN_ABOVE_FRACTION = 0.01  # as the web's speed formatter: narrower is sensor noise
RECONSTRUCTED_NOTE = ("≈ reconstructed: the wrist sensor saturated near release, so the release speed was estimated; "
                      "the range in brackets is where the true release speed likely lies")


def speed_text(mps: float, point: Mapping | None) -> str:
    """"≈21.09 m/s (21.03–21.45)" for a reconstructed peak with a range that matters, as the app
    writes it; a measured one plain, with its range only when it is wider than the noise."""
    text = f"{mps:.2f} m/s"
    low, high = (point or {}).get("peak_speed_low_mps"), (point or {}).get("peak_speed_high_mps")
    if low is not None and high is not None and high - low > INTERVAL_SHOWN_ABOVE_FRACTION * abs(mps):
        text += f" ({low:.2f}–{high:.2f})"
    if (point or {}).get("peak_speed_reconstructed"):
        text = "≈" + text
    if (point or {}).get("accel_source") == "highg":
        text += " (high-g add-on)"
    return text


def athlete_report_html(
    *, athlete_name: str, squad_name: str, trends: Mapping, recent: list[schemas.ThrowPublic]
) -> str:
    """`trends`: crud/stats.athlete_trends' answer (the AthleteTrends JSON)."""
    esc = html.escape
    trend = pio.to_html(figures.trend_figure(trends, athlete_name), include_plotlyjs=True, full_html=False,
                        validate=False)
    by_kg = pio.to_html(figures.implement_figure(trends, athlete_name), include_plotlyjs=False, full_html=False,
                        validate=False)
    pb = trends["personal_best"]
    pb_text = (
        f"{speed_text(pb['peak_speed_mps'], pb)} on {pb['captured_at'][:10]} ({pb['implement_kg']:g} kg)"
        if pb else "no throws yet"
    )
    rows = "\n".join(
        f"<tr><td>{t.captured_at:%Y-%m-%d %H:%M}</td><td>{t.implement_kg:g}</td>"
        f"<td>{esc(speed_text(t.peak_speed_mps, t.model_dump()))}</td>"
        f"<td>{'' if t.release_angle_deg is None else f'{t.release_angle_deg:.0f}'}</td>"
        f"<td>{'' if t.measured_distance_m is None else f'{t.measured_distance_m:.2f}'}</td>"
        f"<td>{esc(', '.join(t.flags))}</td></tr>"
        for t in recent
    )
    implements = "\n".join(
        f"<tr><td>{s['implement_kg']:g}</td><td>{s['count']}</td>"
        f"<td>{esc(speed_text(s['best']['peak_speed_mps'], s['best']))} on {s['best']['captured_at'][:10]}</td>"
        f"<td>{esc(_best_measured_text(s))}</td>"
        f"<td>{s['measured_count']} / {s['reconstructed_count']}</td>"
        f"<td>{s['mean_peak_speed_mps']:.2f}</td></tr>"
        for s in trends["by_implement"]
    )
    return f"""<!doctype html>
<html lang="en"><head><meta charset="utf-8">
<title>MOLADIS report: {esc(athlete_name)}</title>
<style>
body {{ font-family: system-ui, sans-serif; margin: 2rem; color: #222; }}
table {{ border-collapse: collapse; margin: 1rem 0; }}
td, th {{ border: 1px solid #ccc; padding: 0.25rem 0.6rem; text-align: right; }}
th {{ background: #f3f3f3; }}
</style></head><body><main>
<h1>{esc(athlete_name)}</h1>
<p>Squad: {esc(squad_name)} · throws: {trends["count"]} · personal best: {esc(pb_text)}</p>
{trend}
{by_kg}
<h2>By implement</h2>
<table><tr><th>implement (kg)</th><th>throws</th><th>best</th><th>best measured</th>
<th>measured / reconstructed</th><th>mean (m/s)</th></tr>
{implements}
</table>
<p>{esc(RECONSTRUCTED_NOTE)}.</p>
<h2>Recent throws</h2>
<table><tr><th>captured (UTC)</th><th>implement (kg)</th><th>release speed</th><th>release angle (°)</th>
<th>distance (m)</th><th>flags</th></tr>
{rows}
</table>
</main></body></html>
"""


_INLINE_SCRIPT = re.compile(r"<script(?![^>]*\bsrc=)[^>]*>(.*?)</script>", re.S)


def report_csp(page: str) -> str:
    """The report's own Content-Security-Policy: it must work as a saved file, so its scripts
    (plotly.js and the figures) are inline, and each is allowed by its SHA-256, no other script
    may run ('unsafe-inline' stays off) and nothing is fetched from anywhere."""
    hashes = " ".join(
        "'sha256-" + base64.b64encode(hashlib.sha256(body.encode()).digest()).decode() + "'"
        for body in _INLINE_SCRIPT.findall(page)
    )
    return (f"default-src 'none'; script-src {hashes}; style-src 'unsafe-inline'; img-src data: blob:; "
            "font-src data:; base-uri 'none'; form-action 'none'; frame-ancestors 'none'")


def _best_measured_text(stats: Mapping) -> str:
    best = stats["best_measured"]
    return "none measured" if best is None else f"{speed_text(best['peak_speed_mps'], best)} on {best['captured_at'][:10]}"
