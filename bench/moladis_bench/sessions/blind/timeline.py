"""A training session: throws spread over the session, the time between them filled with what
athletes do between throws (watching, shaking out, walking out for the discus and back, talking,
sitting, practice swings, standing in the ring)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from . import activities as act
from .body import Athlete, rot_x, rot_y, rot_z
from .builder import DEG, SessionBuilder
from .throws import stance_position, throw

THROW_BUDGET_S = 14.0  # a throw from stance to rest, generously
MIN_GAP_S = 12.0  # rest and a walk to the ring at the least
LEAD_IN_S = (20.0, 50.0)


@dataclass(frozen=True)
class SessionPlan:
    seed: int
    minutes: float
    throws: int
    left_handed: bool
    speed_level_mps: float  # the athlete's typical rotational release speed
    standing_throws: int  # the first throws of the session are standing throws


def plan_session(seed: int, minutes: float, throws: int | None, hand: str,
                 standing_throws: int | None = None) -> SessionPlan:
    if hand not in ("left", "right"):
        raise ValueError(f"hand must be 'left' or 'right', got {hand!r}")
    if not minutes > 0:
        raise ValueError(f"minutes must be > 0, got {minutes}")
    rng = np.random.default_rng([seed, 1])
    if throws is None:
        throws = max(1, int(round(minutes * rng.uniform(20, 40) / 60)))
    if throws < 0:
        raise ValueError(f"throws must be >= 0, got {throws}")
    need_s = LEAD_IN_S[0] + throws * (THROW_BUDGET_S + MIN_GAP_S)
    if need_s > minutes * 60:
        raise ValueError(f"{throws} throws need at least {need_s / 60:.1f} minutes "
                         f"({THROW_BUDGET_S + MIN_GAP_S:.0f} s each), got {minutes} minutes")
    if standing_throws is None:
        standing_throws = int(rng.integers(2, 6)) if rng.random() < 0.4 else 0
    standing_throws = min(standing_throws, throws)
    return SessionPlan(seed=seed, minutes=float(minutes), throws=int(throws),
                       left_handed=hand == "left", speed_level_mps=float(rng.uniform(15, 23)),
                       standing_throws=int(standing_throws))


def draw_mount(rng: np.random.Generator) -> np.ndarray:
    """How the band sits: the sensor's x along the forearm (or reversed), turned round the
    forearm by any angle, tilted a few degrees."""
    flip = rot_z(np.array([math.pi if rng.random() < 0.3 else 0.0]))[0]
    roll = rot_x(np.array([rng.uniform(0, 2 * math.pi)]))[0]
    tilt = rot_y(np.array([rng.uniform(-8, 8) * DEG]))[0] @ rot_z(np.array([rng.uniform(-8, 8) * DEG]))[0]
    return roll @ tilt @ flip


def _landing_point(rng: np.random.Generator, speed_mps: float, launch_deg: float) -> tuple[float, float]:
    dist = float(np.clip(speed_mps**2 * math.sin(2 * launch_deg * DEG) / 9.81, 20.0, 75.0))
    dist *= rng.uniform(0.9, 1.1)
    bearing = rng.uniform(-15, 15) * DEG
    return dist * math.cos(bearing), dist * math.sin(bearing)


def _fill_gap(sb: SessionBuilder, until_s: float, last_throw: dict | None,
              next_rotational: bool | None) -> None:
    """Between throws (or before the first, or after the last): fill the time to `until_s`
    with plausible activities, ending (if a throw follows) in the ring at its stance."""
    r = sb.rng
    walk_speed = r.uniform(1.2, 1.6)

    def left() -> float:
        return until_s - sb.t

    if last_throw is not None:
        act.stand(sb, r.uniform(1.5, 5.0), still=True, posture="watching the throw")
        if r.random() < 0.35 and left() > 20:
            act.shake_out(sb, r.uniform(2.0, 5.0))
        landing = _landing_point(r, last_throw["speed"], last_throw["launch"])
        walk_out_s = 2 * (math.hypot(*landing) / walk_speed + 2.5) + 4.0
        if r.random() < 0.75 and left() > walk_out_s + 20:
            act.walk_to(sb, *landing, walk_speed, kind="walk_out")
            act.pick_up(sb)
            if r.random() < 0.2 and left() > walk_out_s / 2 + 30:
                act.talk(sb, r.uniform(5, 15))
            act.walk_to(sb, -2.2, r.uniform(-1.5, 1.5), walk_speed, kind="walk_back")
        elif left() > 18:
            act.walk_to(sb, r.uniform(-3, -1.5), r.choice([-3.0, 3.0]), walk_speed, kind="walk")
            act.pick_up(sb)
    if r.random() < 0.4 and left() > 25:
        act.talk(sb, min(r.uniform(5, 40), left() - 18))
    if r.random() < 0.15 and left() > 70:
        act.sit(sb, min(r.uniform(20, 120), left() - 40))
    if r.random() < 0.35 and left() > 25:
        act.stand(sb, r.uniform(1, 3), still=False)
        act.dry_swings(sb)
    target = stance_position(next_rotational) if next_rotational is not None else None
    approach_s = 0.0
    if target is not None:
        x, y = sb.position()
        approach_s = math.hypot(target[0] - x, target[1] - y) / walk_speed + 3.0
    while left() - approach_s > 2.0:
        chunk = min(left() - approach_s, r.uniform(2, 12))
        act.stand(sb, chunk, still=r.random() < 0.5)
    if target is not None:
        act.walk_to(sb, *target, walk_speed, kind="walk_to_ring")


def build_session(plan: SessionPlan) -> SessionBuilder:
    rng = np.random.default_rng([plan.seed, 2])
    athlete = Athlete.draw(rng, plan.left_handed)
    sb = SessionBuilder(rng, athlete, draw_mount(rng))
    total_s = plan.minutes * 60
    lead = rng.uniform(*LEAD_IN_S)
    tail = rng.uniform(5, 20)
    free = total_s - lead - tail - plan.throws * THROW_BUDGET_S
    weights = rng.uniform(0.6, 1.4, size=max(plan.throws - 1, 0))
    gaps = free * weights / weights.sum() if len(weights) else np.zeros(0)
    starts = lead + np.concatenate(([0.0], np.cumsum(gaps + THROW_BUDGET_S)))[:plan.throws]
    last = None
    for i, start in enumerate(starts):
        rotational = i >= plan.standing_throws
        _fill_gap(sb, float(start), last, rotational)
        if rotational:
            speed = float(np.clip(plan.speed_level_mps * (1 + rng.normal(0, 0.06)), 12.0, 26.0))
        else:
            speed = float(np.clip(plan.speed_level_mps * rng.uniform(0.6, 0.8), 9.0, 18.0))
        launch = float(rng.uniform(30, 40))
        still = float(rng.uniform(1.0, 3.0)) if rng.random() < 0.7 else 0.0
        throw(sb, rotational=rotational, speed_mps=speed, launch_deg=launch, still_before_s=still,
              n_swings=int(rng.integers(1, 4)), swing_speed_mps=float(rng.uniform(3.0, 7.0)))
        last = {"speed": speed, "launch": launch}
    _fill_gap(sb, total_s - 3.0, last, None)
    act.stand(sb, max(total_s - sb.t, 0.5), still=True, posture="end of session")
    sb.finalize_stills()
    return sb
