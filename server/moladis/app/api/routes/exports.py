"""CSV exports and figures: views of stored throws, computed on request."""

from __future__ import annotations

import csv
import datetime as dt
import io

from fastapi import APIRouter, Query, Response
from fastapi.responses import HTMLResponse

from moladis.app import figures, report, schemas
from moladis.app.api.deps import CurrentUser, SessionDep, VisibleAthlete, VisibleSquad, VisibleThrow
from moladis.app.api.responses import PrebuiltJSON
from moladis.app.api.release import ReleasingRoute
from moladis.app.crud import access
from moladis.app.crud import throws as crud
from moladis.app.crud.speed_distance import FIT_COLUMNS, fit_cells, fits_by_athlete_implement
from moladis.app.crud.stats import athlete_trends, squad_comparison
from moladis.app.models import Athlete, Squad, Throw
from sqlalchemy import select

router = APIRouter(route_class=ReleasingRoute)

HISTORY_COLUMNS = (
    "throw_id", "captured_at", "implement_kg", "peak_speed_mps", "peak_time_s", "release_height_m",
    "release_angle_deg", "clipped_ms", "measured_distance_m", "session_id", "device_id", "sensor_model",
    "pipeline_version", "flags", "notes",
    # issue 23: release speed against distance, the athlete's fit for this implement over the
    # rows of this file (crud/speed_distance.py), and this throw's distance from its line
    *FIT_COLUMNS,
)


def _csv(header: tuple[str, ...] | list[str], rows, filename: str) -> Response:  # noqa: ANN001
    buf = io.StringIO()
    writer = csv.writer(buf, lineterminator="\r\n")  # RFC 4180; it also quotes a CR inside a cell
    writer.writerow(header)
    writer.writerows(rows)
    return Response(
        buf.getvalue(), media_type="text/csv",
        headers={"Content-Disposition": f'attachment; filename="{filename}"'},
    )


FORMULA_STARTS = ("=", "+", "-", "@", "\t", "\r")


def _text(value: str) -> str:
    """A free-text cell a spreadsheet would run as a formula gets a leading apostrophe (OWASP,
    CSV injection); numbers are written by _fmt and never pass through here."""
    return "'" + value if value.startswith(FORMULA_STARTS) else value


def _fmt(value: object) -> str:
    if value is None:
        return ""
    if isinstance(value, float):
        return f"{value:.6g}"
    return str(value)


@router.get("/throws/{throw_id}/export.csv", tags=["exports"], response_class=Response,
            responses={200: {"content": {"text/csv": {}}}})
def export_throw_csv(throw: VisibleThrow, db: SessionDep) -> Response:
    """The server trajectory, one row per raw sample."""
    arr = crud.server_arrays(crud.get_data(db, throw=throw))
    rows = ([f"{v:.6g}" for v in row] for row in arr.astype(float).tolist())
    return _csv(crud.TRAJ_COLUMNS, rows, f"throw-{throw.id}.csv")


@router.get("/athletes/{athlete_id}/throws.csv", tags=["exports"], response_class=Response,
            responses={200: {"content": {"text/csv": {}}}})
def export_athlete_csv(
    athlete: VisibleAthlete,
    db: SessionDep,
    date_from: dt.date | None = None,
    date_to: dt.date | None = None,
    implement_kg: float | None = None,
) -> Response:
    """The athlete's throw history, oldest first."""
    stmt = crud.apply_filters(
        select(Throw).where(Throw.athlete_id == athlete.id),
        date_from=date_from, date_to=date_to, implement_kg=implement_kg,
    ).order_by(Throw.captured_at, Throw.id)
    throws = list(db.scalars(stmt))
    fits = fits_by_athlete_implement(throws)
    rows = (_history_row(t, fits) for t in throws)
    return _csv(HISTORY_COLUMNS, rows, f"athlete-{athlete.id}-throws.csv")


def _history_row(t: Throw, fits: dict) -> list[str]:
    return [_fmt(t.id), t.captured_at.isoformat(), _fmt(t.implement_kg), _fmt(t.peak_speed_mps), _fmt(t.peak_time_s),
            _fmt(t.release_height_m), _fmt(t.release_angle_deg), _fmt(t.clipped_ms), _fmt(t.measured_distance_m),
            _fmt(t.session_id), _fmt(t.device_id), _text(t.sensor_model), _text(t.pipeline_version),
            _text(";".join(t.flags)), _text(t.notes), *(_fmt(v) for v in fit_cells(t, fits))]


SQUAD_COLUMNS = ("athlete_id", "athlete_name", *HISTORY_COLUMNS)


@router.get("/squads/{squad_id}/throws.csv", tags=["exports"], response_class=Response,
            responses={200: {"content": {"text/csv": {}}}})
def export_squad_csv(
    squad: VisibleSquad,
    user: CurrentUser,
    db: SessionDep,
    date_from: dt.date | None = None,
    date_to: dt.date | None = None,
    implement_kg: float | None = None,
) -> Response:
    """Every throw of the squad's athletes (same filters as the comparison), by athlete name then
    oldest first; the athlete CSV's columns after athlete_id and athlete_name. Only the athletes
    the caller may see one by one: a coach gets the whole squad, an athlete their own rows."""
    stmt = crud.apply_filters(
        select(Throw, Athlete.name).join(Athlete, Throw.athlete_id == Athlete.id)
        .where(Athlete.squad_id == squad.id, access.athlete_filter(user)),
        date_from=date_from, date_to=date_to, implement_kg=implement_kg,
    ).order_by(Athlete.name, Athlete.id, Throw.captured_at, Throw.id)
    found = list(db.execute(stmt))
    fits = fits_by_athlete_implement(t for t, _ in found)
    rows = ([str(t.athlete_id), _text(name), *_history_row(t, fits)] for t, name in found)
    return _csv(SQUAD_COLUMNS, rows, f"squad-{squad.id}-throws.csv")


@router.get("/throws/{throw_id}/figures/speed", tags=["figures"])
def throw_speed_figure(throw: VisibleThrow, db: SessionDep) -> dict:
    """Plotly figure JSON: hand speed over time (server and device), peak marked."""
    data = crud.get_data(db, throw=throw)
    fig = figures.speed_figure({"peak_time_s": throw.peak_time_s, "peak_speed_mps": throw.peak_speed_mps},
                               crud.server_arrays(data), crud.device_arrays(data))
    return PrebuiltJSON(fig)


@router.get("/athletes/{athlete_id}/figures/trend", tags=["figures"])
def athlete_trend_figure(
    athlete: VisibleAthlete,
    db: SessionDep,
    date_from: dt.date | None = None,
    date_to: dt.date | None = None,
    implement_kg: float | None = None,
    rolling_n: int = Query(default=10, ge=1, le=1000),
    measured_only: bool = Query(default=False, description="only throws whose peak was measured, not reconstructed"),
) -> dict:
    """Plotly figure JSON: every throw, best of each day, rolling best, personal best."""
    trends = athlete_trends(db, athlete=athlete, rolling_n=rolling_n, date_from=date_from, date_to=date_to,
                            implement_kg=implement_kg, measured_only=measured_only)
    return PrebuiltJSON(figures.trend_figure(trends, athlete.name))


@router.get("/athletes/{athlete_id}/figures/implements", tags=["figures"])
def athlete_implement_figure(athlete: VisibleAthlete, db: SessionDep) -> dict:
    """Plotly figure JSON: best and mean peak speed per implement mass."""
    return PrebuiltJSON(figures.implement_figure(athlete_trends(db, athlete=athlete, rolling_n=1), athlete.name))


@router.get("/squads/{squad_id}/figures/comparison", tags=["figures"])
def squad_comparison_figure(
    squad: VisibleSquad,
    user: CurrentUser,
    db: SessionDep,
    date_from: dt.date | None = None,
    date_to: dt.date | None = None,
    implement_kg: float | None = None,
    measured_only: bool = Query(default=False, description="only throws whose peak was measured, not reconstructed"),
) -> dict:
    """Plotly figure JSON: a box of peak speeds per athlete (athletes: as for the comparison)."""
    access.require_squad_stats_reader(user, squad)
    cmp = squad_comparison(db, squad_id=squad.id, date_from=date_from, date_to=date_to, implement_kg=implement_kg,
                           measured_only=measured_only)
    return PrebuiltJSON(figures.squad_figure(cmp, squad.name))


# The page is HTML but its errors are JSON like everywhere else (FastAPI would file them under
# text/html after the route's response class).
JSON_ERRORS = {
    code: {"description": text, "content": {"application/json": {"schema": {"$ref": "#/components/schemas/ErrorPublic"}}}}
    for code, text in ((401, "Not logged in"), (403, "Not allowed"), (404, "Not found, or not visible to you"),
                       (422, "Invalid request"))
}


@router.get("/athletes/{athlete_id}/report", tags=["reports"], response_class=HTMLResponse, responses=JSON_ERRORS)
def athlete_report(athlete: VisibleAthlete, db: SessionDep) -> HTMLResponse:
    """A self-contained HTML report (plotly.js inlined): trends, implements, recent throws."""
    trends = athlete_trends(db, athlete=athlete, rolling_n=10)
    recent = db.scalars(
        select(Throw).where(Throw.athlete_id == athlete.id).order_by(Throw.captured_at.desc()).limit(30)
    )
    squad = db.get(Squad, athlete.squad_id)
    page = report.athlete_report_html(
        athlete_name=athlete.name, squad_name=squad.name if squad else "",
        trends=trends, recent=[schemas.ThrowPublic.model_validate(t) for t in recent],
    )
    return HTMLResponse(page, headers={"Content-Disposition": f'inline; filename="athlete-{athlete.id}-report.html"',
                                       "Content-Security-Policy": report.report_csp(page)})
