"""Plotly figures (Python), served as figure JSON for the web and embedded in the HTML report."""

from __future__ import annotations

import json

import numpy as np
import plotly.graph_objects as go

from moladis.app import schemas

LAYOUT = dict(template="plotly_white", margin=dict(l=60, r=20, t=50, b=50), legend=dict(orientation="h"))


def figure_json(fig: go.Figure) -> dict:
    """Plain JSON (numpy arrays become lists), ready for Plotly.newPlot(data, layout)."""
    return json.loads(fig.to_json())


def _list(values: np.ndarray) -> list[float]:
    return [round(v, 5) for v in np.asarray(values, dtype=float).tolist()]


def speed_figure(throw: schemas.ThrowPublic, server: np.ndarray, device: np.ndarray | None) -> go.Figure:
    fig = go.Figure()
    # Lists, not numpy arrays: plotly would send numpy as base64 typed arrays ("bdata").
    fig.add_trace(go.Scatter(x=_list(server[:, 0]), y=_list(server[:, 7]), mode="lines", name="server (pipeline)"))
    if device is not None:
        fig.add_trace(go.Scatter(x=_list(device[:, 0]), y=_list(device[:, 7]), mode="lines", name="device",
                                 line=dict(dash="dot")))
    fig.add_trace(go.Scatter(
        x=[throw.peak_time_s], y=[throw.peak_speed_mps], mode="markers", name="peak",
        marker=dict(size=10, symbol="star"),
    ))
    fig.update_layout(title=f"Hand speed, peak {throw.peak_speed_mps:.2f} m/s", xaxis_title="time (s)",
                      yaxis_title="speed (m/s)", **LAYOUT)
    return fig


def trend_figure(trends: schemas.AthleteTrends, name: str) -> go.Figure:
    fig = go.Figure()
    # Measured and reconstructed throws (the accelerometer clipped near the peak) are told apart:
    # open markers with their interval as error bars, so a coach sees which points are estimates.
    for reconstructed, label, symbol in ((False, "throw", "circle"), (True, "throw (reconstructed)", "circle-open")):
        points = [p for p in trends.per_throw if bool(p.peak_speed_reconstructed) == reconstructed]
        if not points:
            continue
        error_y = None
        if reconstructed:
            error_y = dict(
                type="data", symmetric=False, thickness=1, width=0,
                array=[max((p.peak_speed_high_mps or p.peak_speed_mps) - p.peak_speed_mps, 0.0) for p in points],
                arrayminus=[max(p.peak_speed_mps - (p.peak_speed_low_mps or p.peak_speed_mps), 0.0) for p in points],
            )
        fig.add_trace(go.Scatter(
            x=[p.captured_at for p in points], y=[p.peak_speed_mps for p in points],
            mode="markers", name=label, marker=dict(size=5 if not reconstructed else 6, opacity=0.6, symbol=symbol),
            error_y=error_y,
            customdata=[[str(p.throw_id), p.implement_kg] for p in points],
            hovertemplate="%{y:.2f} m/s, %{customdata[1]} kg" + (" (reconstructed)" if reconstructed else "") + "<extra></extra>",
        ))
    fig.add_trace(go.Scatter(
        x=[str(d.date) for d in trends.per_day], y=[d.best_peak_speed_mps for d in trends.per_day],
        mode="lines+markers", name="best of the day",
    ))
    fig.add_trace(go.Scatter(
        x=[p.captured_at for p in trends.per_throw], y=trends.rolling_best_mps,
        mode="lines", name=f"best of last {trends.rolling_n}", line=dict(shape="hv"),
    ))
    if trends.personal_best is not None:
        pb = trends.personal_best
        fig.add_trace(go.Scatter(
            x=[pb.captured_at], y=[pb.peak_speed_mps], mode="markers",
            name="personal best (reconstructed)" if pb.peak_speed_reconstructed else "personal best",
            marker=dict(size=14, symbol="star"),
        ))
    fig.update_layout(title=f"{name}: peak hand speed", xaxis_title="date", yaxis_title="peak speed (m/s)", **LAYOUT)
    return fig


def implement_figure(trends: schemas.AthleteTrends, name: str) -> go.Figure:
    kgs = [f"{s.implement_kg:g} kg" for s in trends.by_implement]
    fig = go.Figure()
    fig.add_trace(go.Bar(x=kgs, y=[s.best_peak_speed_mps for s in trends.by_implement], name="best"))
    fig.add_trace(go.Bar(x=kgs, y=[s.mean_peak_speed_mps for s in trends.by_implement], name="mean"))
    fig.update_layout(title=f"{name}: by implement", yaxis_title="peak speed (m/s)", barmode="group", **LAYOUT)
    return fig


def squad_figure(cmp: schemas.SquadComparison, squad_name: str) -> go.Figure:
    """Box per athlete from the quartiles (so the figure does not ship every throw)."""
    fig = go.Figure()
    rows = [a for a in cmp.athletes if a.count]
    fig.add_trace(go.Box(
        x=[a.name for a in rows],
        q1=[a.p25_peak_speed_mps for a in rows],
        median=[a.median_peak_speed_mps for a in rows],
        q3=[a.p75_peak_speed_mps for a in rows],
        lowerfence=[a.min_peak_speed_mps for a in rows],
        upperfence=[a.max_peak_speed_mps for a in rows],
        mean=[a.mean_peak_speed_mps for a in rows],
        name="peak speed",
    ))
    fig.update_layout(title=f"{squad_name}: peak speed by athlete", yaxis_title="peak speed (m/s)", **LAYOUT)
    return fig
