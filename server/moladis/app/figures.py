"""Plotly figures as plain figure JSON ({"data", "layout"}), served to the web and embedded in
the HTML report. The headline number is named as the app names it, "release speed" (issue 23:
the hand's peak speed at release, at the wrist); "hand speed" is the curve over time.

Built as dicts, not `plotly.graph_objects.Figure`s: validating every trace property and then
`to_json()` + `json.loads()` cost 49 % of a trend figure request (bench/server.md, profile of
8b03058), for the same JSON. plotly.js reads exactly these keys; the report renders them with
`plotly.io.to_html`. The template is plotly's own "plotly_white", expanded once per process.
"""

from __future__ import annotations

import functools
from collections.abc import Mapping, Sequence

import numpy as np


@functools.cache
def _template() -> dict:
    import plotly.io as pio

    return pio.templates["plotly_white"].to_plotly_json()


def layout(**kw: object) -> dict:
    return {"template": _template(), "margin": {"l": 60, "r": 20, "t": 50, "b": 50},
            "legend": {"orientation": "h"}, **kw}


def _title(text: str) -> dict:
    return {"text": text}


def _list(values: np.ndarray) -> list[float]:
    # Lists, not numpy arrays: plotly would send numpy as base64 typed arrays ("bdata").
    return [round(v, 5) for v in np.asarray(values, dtype=float).tolist()]


def speed_figure(throw: Mapping, server: np.ndarray, device: np.ndarray | None) -> dict:
    data = [{"type": "scatter", "x": _list(server[:, 0]), "y": _list(server[:, 7]), "mode": "lines",
             "name": "server (pipeline)"}]
    if device is not None:
        data.append({"type": "scatter", "x": _list(device[:, 0]), "y": _list(device[:, 7]), "mode": "lines",
                     "name": "device", "line": {"dash": "dot"}})
    data.append({"type": "scatter", "x": [throw["peak_time_s"]], "y": [throw["peak_speed_mps"]], "mode": "markers",
                 "name": "release", "marker": {"size": 10, "symbol": "star"}})
    return {"data": data, "layout": layout(title=_title(f"Hand speed, release speed {throw['peak_speed_mps']:.2f} m/s"),
                                           xaxis={"title": _title("time (s)")},
                                           yaxis={"title": _title("hand speed (m/s)")})}


def trend_figure(trends: Mapping, name: str) -> dict:
    """`trends` as crud/stats.athlete_trends returns it (the AthleteTrends JSON)."""
    data = []
    per_throw: Sequence[Mapping] = trends["per_throw"]
    # Measured and reconstructed throws (the accelerometer clipped near the peak) are told apart:
    # open markers with their interval as error bars, so a coach sees which points are estimates.
    for reconstructed, label, symbol in ((False, "throw", "circle"), (True, "throw (reconstructed)", "circle-open")):
        points = [p for p in per_throw if bool(p["peak_speed_reconstructed"]) == reconstructed]
        if not points:
            continue
        trace = {
            "type": "scatter", "x": [p["captured_at"] for p in points], "y": [p["peak_speed_mps"] for p in points],
            "mode": "markers", "name": label,
            "marker": {"size": 6 if reconstructed else 5, "opacity": 0.6, "symbol": symbol},
            "customdata": [[str(p["throw_id"]), p["implement_kg"]] for p in points],
            "hovertemplate": "%{y:.2f} m/s, %{customdata[1]} kg" + (" (reconstructed)" if reconstructed else "")
                             + "<extra></extra>",
        }
        if reconstructed:
            trace["error_y"] = {
                "type": "data", "symmetric": False, "thickness": 1, "width": 0,
                "array": [max((p["peak_speed_high_mps"] or p["peak_speed_mps"]) - p["peak_speed_mps"], 0.0)
                          for p in points],
                "arrayminus": [max(p["peak_speed_mps"] - (p["peak_speed_low_mps"] or p["peak_speed_mps"]), 0.0)
                               for p in points],
            }
        data.append(trace)
    data.append({"type": "scatter", "x": [str(d["date"]) for d in trends["per_day"]],
                 "y": [d["best_peak_speed_mps"] for d in trends["per_day"]], "mode": "lines+markers",
                 "name": "best of the day"})
    data.append({"type": "scatter", "x": [p["captured_at"] for p in per_throw], "y": trends["rolling_best_mps"],
                 "mode": "lines", "name": f"best of last {trends['rolling_n']}", "line": {"shape": "hv"}})
    pb = trends["personal_best"]
    if pb is not None:
        data.append({"type": "scatter", "x": [pb["captured_at"]], "y": [pb["peak_speed_mps"]], "mode": "markers",
                     "name": "personal best (reconstructed)" if pb["peak_speed_reconstructed"] else "personal best",
                     "marker": {"size": 14, "symbol": "star"}})
    return {"data": data, "layout": layout(title=_title(f"{name}: release speed"), xaxis={"title": _title("date")},
                                           yaxis={"title": _title("release speed (m/s)")})}


def implement_figure(trends: Mapping, name: str) -> dict:
    by_kg = trends["by_implement"]
    kgs = [f"{s['implement_kg']:g} kg" for s in by_kg]
    data = [{"type": "bar", "x": kgs, "y": [s["best_peak_speed_mps"] for s in by_kg], "name": "best"},
            {"type": "bar", "x": kgs, "y": [s["mean_peak_speed_mps"] for s in by_kg], "name": "mean"}]
    return {"data": data, "layout": layout(title=_title(f"{name}: by implement"),
                                           yaxis={"title": _title("release speed (m/s)")}, barmode="group")}


def squad_figure(cmp: Mapping, squad_name: str) -> dict:
    """Box per athlete from the quartiles (so the figure does not ship every throw)."""
    rows = [a for a in cmp["athletes"] if a["count"]]
    box = {
        "type": "box", "x": [a["name"] for a in rows],
        **{key: [a[f"{col}_peak_speed_mps"] for a in rows] for key, col in (
            ("q1", "p25"), ("median", "median"), ("q3", "p75"), ("lowerfence", "min"), ("upperfence", "max"),
            ("mean", "mean"))},
        "name": "release speed",
    }
    return {"data": [box], "layout": layout(title=_title(f"{squad_name}: release speed by athlete"),
                                            yaxis={"title": _title("release speed (m/s)")})}
