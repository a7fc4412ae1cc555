"""The session under construction: the body's channels, a time cursor and the ground truth."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .body import Athlete, Body

DEG = math.pi / 180.0
# Angles of the standing posture with the arm hanging at the side (degrees; see body.py).
HANG_DEG = {"arm_az": 0.0, "arm_el": -86.0, "humeral": 0.0, "elbow_flex": 12.0, "pronation": 0.0}
ANGLE_CHANNELS = ("yaw", "bend", "arm_az", "arm_el", "humeral", "elbow_flex", "pronation")
STILL_MARGIN_SIGMAS = 4.0  # a still interval starts this many sigmas after the last move's centre


@dataclass
class Truth:
    activities: list[dict] = field(default_factory=list)
    stills: list[dict] = field(default_factory=list)
    throws: list[dict] = field(default_factory=list)


class SessionBuilder:
    def __init__(self, rng: np.random.Generator, athlete: Athlete, mount: np.ndarray):
        self.rng = rng
        self.athlete = athlete
        start = {"bx": -6.0, "by": -4.0, "hip_z": athlete.hip_height_m, "yaw": 0.0, "bend": 0.0,
                 "shoulder_off": athlete.shoulder_half_width_m}
        start.update({k: v * DEG for k, v in HANG_DEG.items()})
        self.body = Body(athlete, mount, start)
        self.t = 0.0
        self.truth = Truth()

    # -- channel helpers ------------------------------------------------------------------
    def value(self, name: str) -> float:
        """Settled value of a channel (radians for angles)."""
        return self.body.ch[name].end_value

    def pose_to(self, tc: float, s: float, **targets_deg_or_m: float) -> None:
        """Move channels smoothly to targets, half done at tc; angles in degrees, lengths in m."""
        for name, target in targets_deg_or_m.items():
            value = target * DEG if name in ANGLE_CHANNELS else target
            self.body.ch[name].move_to(tc, value, s)

    def hang(self, tc: float, s: float) -> None:
        self.pose_to(tc, s, **HANG_DEG, bend=0.0)
        self.body.ch["hip_z"].move_to(tc, self.athlete.hip_height_m, s)
        self.body.ch["shoulder_off"].move_to(tc, self.athlete.shoulder_half_width_m, s)

    def face(self, tc: float, s: float, heading_rad: float) -> None:
        """Turn the trunk to a heading by the shorter way round (yaw is unwrapped)."""
        yaw = self.value("yaw")
        delta = (heading_rad - yaw + math.pi) % (2 * math.pi) - math.pi
        self.body.ch["yaw"].step(tc, delta, s)

    def settled_after(self) -> float:
        """Time after which every term added so far is still to within its tails."""
        latest = 0.0
        for c in self.body.ch.values():
            for tc, s, _ in c.steps + c.ramps:
                latest = max(latest, tc + STILL_MARGIN_SIGMAS * s)
            for _, t_off, s, *_ in c.waves:
                latest = max(latest, t_off + STILL_MARGIN_SIGMAS * s)
        for pl in self.body.planes:
            latest = max(latest, pl.t_off + STILL_MARGIN_SIGMAS * pl.s_off)
        return latest

    def finalize_stills(self, min_s: float = 0.5) -> None:
        """Trim every still interval to where no move (other than its own sway) has begun or
        is still settling, within STILL_MARGIN_SIGMAS; drop what is left shorter than min_s."""
        starts, ends = [], []  # each term's motion span
        sway = {(round(st["start_s"], 4), round(st["end_s"], 4)) for st in self.truth.stills}
        for c in self.body.ch.values():
            for tc, s, _ in c.steps + c.ramps:
                starts.append(tc - STILL_MARGIN_SIGMAS * s)
                ends.append(tc + STILL_MARGIN_SIGMAS * s)
            for t_on, t_off, s, *_ in c.waves:
                if (round(t_on, 4), round(t_off, 4)) in sway:
                    continue
                starts.append(t_on - STILL_MARGIN_SIGMAS * s)
                ends.append(t_off + STILL_MARGIN_SIGMAS * s)
        for pl in self.body.planes:
            starts.append(pl.t_on - STILL_MARGIN_SIGMAS * pl.s_on)
            ends.append(pl.t_off + STILL_MARGIN_SIGMAS * pl.s_off)
        starts_a, ends_a = np.array(starts), np.array(ends)
        kept = []
        for st in self.truth.stills:
            a, b = st["start_s"], st["end_s"]
            overlap = (starts_a < b) & (ends_a > a)
            # Motion overlapping the interval: keep the longest motion-free stretch inside it.
            edges = sorted([a, b] + [x for x in np.concatenate([starts_a[overlap], ends_a[overlap]])
                                     if a < x < b])
            best = (0.0, a, a)
            for lo, hi in zip(edges[:-1], edges[1:]):
                mid = 0.5 * (lo + hi)
                busy = ((starts_a < mid) & (ends_a > mid)).any()
                if not busy and hi - lo > best[0]:
                    best = (hi - lo, lo, hi)
            if best[0] >= min_s:
                kept.append({**st, "start_s": round(best[1], 4), "end_s": round(best[2], 4)})
        self.truth.stills = kept

    def position(self) -> tuple[float, float]:
        return self.value("bx"), self.value("by")

    # -- truth ----------------------------------------------------------------------------
    def activity(self, kind: str, start_s: float, end_s: float, **info) -> None:
        self.truth.activities.append({"kind": kind, "start_s": round(start_s, 4),
                                      "end_s": round(end_s, 4), **info})

    def still(self, start_s: float, end_s: float, posture: str) -> None:
        if end_s - start_s >= 0.3:
            self.truth.stills.append({"start_s": round(start_s, 4), "end_s": round(end_s, 4),
                                      "posture": posture})

    def sway(self, t0: float, t1: float, amp_scale: float = 1.0) -> None:
        """Postural sway of a person standing 'still': millimetres and tenths of a degree."""
        if t1 - t0 < 1.0:
            return
        r = self.rng
        s = 0.3
        self.body.ch["bx"].wave(t0, t1, s, amp_scale * r.uniform(0.001, 0.003), r.uniform(0.15, 0.4),
                                r.uniform(0, 2 * math.pi))
        self.body.ch["by"].wave(t0, t1, s, amp_scale * r.uniform(0.001, 0.003), r.uniform(0.15, 0.4),
                                r.uniform(0, 2 * math.pi))
        self.body.ch["arm_el"].wave(t0, t1, s, amp_scale * r.uniform(0.05, 0.2) * DEG,
                                    r.uniform(0.2, 0.5), r.uniform(0, 2 * math.pi))
