"""A self-contained HTML report per athlete: plotly.js inlined once, no network needed."""

from __future__ import annotations

import base64
import hashlib
import html
import re

from moladis.app import figures, schemas


def athlete_report_html(
    *, athlete_name: str, squad_name: str, trends: schemas.AthleteTrends, recent: list[schemas.ThrowPublic]
) -> str:
    esc = html.escape
    trend = figures.trend_figure(trends, athlete_name).to_html(include_plotlyjs=True, full_html=False)
    by_kg = figures.implement_figure(trends, athlete_name).to_html(include_plotlyjs=False, full_html=False)
    pb = trends.personal_best
    pb_text = (
        f"{pb.peak_speed_mps:.2f} m/s on {pb.captured_at:%Y-%m-%d} ({pb.implement_kg:g} kg)" if pb else "no throws yet"
    )
    rows = "\n".join(
        f"<tr><td>{t.captured_at:%Y-%m-%d %H:%M}</td><td>{t.implement_kg:g}</td>"
        f"<td>{t.peak_speed_mps:.2f}</td>"
        f"<td>{'' if t.release_angle_deg is None else f'{t.release_angle_deg:.0f}'}</td>"
        f"<td>{'' if t.measured_distance_m is None else f'{t.measured_distance_m:.2f}'}</td>"
        f"<td>{esc(', '.join(t.flags))}</td></tr>"
        for t in recent
    )
    implements = "\n".join(
        f"<tr><td>{s.implement_kg:g}</td><td>{s.count}</td><td>{s.best_peak_speed_mps:.2f}</td>"
        f"<td>{s.mean_peak_speed_mps:.2f}</td></tr>"
        for s in trends.by_implement
    )
    return f"""<!doctype html>
<html lang="en"><head><meta charset="utf-8">
<title>MOLADIS report: {esc(athlete_name)}</title>
<style>
body {{ font-family: system-ui, sans-serif; margin: 2rem; color: #222; }}
table {{ border-collapse: collapse; margin: 1rem 0; }}
td, th {{ border: 1px solid #ccc; padding: 0.25rem 0.6rem; text-align: right; }}
th {{ background: #f3f3f3; }}
</style></head><body>
<h1>{esc(athlete_name)}</h1>
<p>Squad: {esc(squad_name)} · throws: {trends.count} · personal best: {esc(pb_text)}</p>
{trend}
{by_kg}
<h2>By implement</h2>
<table><tr><th>implement (kg)</th><th>throws</th><th>best (m/s)</th><th>mean (m/s)</th></tr>
{implements}
</table>
<h2>Recent throws</h2>
<table><tr><th>captured (UTC)</th><th>implement (kg)</th><th>peak speed (m/s)</th><th>release angle (°)</th>
<th>distance (m)</th><th>flags</th></tr>
{rows}
</table>
</body></html>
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
