"""The high-g add-on (issue 14): align the second accelerometer to the IMU, then measure through the clip.

Alignment. The two parts sit side by side on the wrist, so away from clipping they read the same
specific force up to the mounting rotation, each part's own scale and offset (an ADXL375's
sensitivity is only specified to about +-10 %, its 0 g offset to a few hundred mg: a bench
calibration, six still positions, takes those out before use; what is left is fitted), and the
rigid-body difference of two points a few cm apart on a fast-turning wrist (at 2000 dps a 2 cm
offset reads ~2.5 g more): f_imu = f_highg - ([w]x^2 + [w']x) r / g0, with w from the gyroscope.
So imu ~= R @ highg + c - M(w, w') r is fitted (R a rotation, c, r: 9 unknowns) on
every sample where the IMU did not clip (still periods and wind-up, which spans +-16 g on the
radial axes). A = rotation @ stretch (polar
decomposition) gives the mounting rotation that is reported. The residual (RMS, g) is what the
map cannot explain: both parts' noise when the mounting held, a multiple of it when the breakout
moved during the capture; then the add-on is not used and the capture says `highg_misaligned`.

Fusion. Where the IMU axis is unclipped both parts measure it, combined by inverse-variance
weights from their noise on the opening still (so the IMU dominates, but the blend is continuous
in the noise levels); where it clips the aligned high-g sample alone is the measurement.
The clipped samples' neighbours (CLIP_GUARD samples) count as clipped: the IMU's response is not
linear right at saturation.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

CLIP_GUARD = 2  # samples either side of an IMU clip that the high-g part also takes over
MIN_PAIRS = 50  # fewer unclipped paired samples: no alignment, the add-on is not used
# The mounting moved when the residual, in any quarter of the fitted samples (a move shows up in
# the part of the capture after it), exceeds this many times the two parts' joint still noise
# (aligned, the residual is that noise: ratio ~1.0 on every generator), with an absolute floor
# because a quantised still can read near zero noise.
MISALIGNED_NOISE_RATIO = 1.5
RESIDUAL_CHUNKS = 4
MISALIGNED_FLOOR_G = 0.15
G0 = 9.80665  # m/s^2 per g (types.STANDARD_GRAVITY_MPS2)
# The sensitivity error (one sigma, each axis on its own) a six-position bench calibration leaves
# on the add-on (sensors.HIGHG_ADDONS); the interval takes SCALE_Z sigma of its effect on the peak.
SCALE_SIGMA = 0.005
SCALE_Z = 2.0
NEAR_RANGE = 0.95  # a high-g reading this close to its own full scale is treated as clipped
ALIGN_ROUNDS = 8  # alternations of the rotation and the (offset, lever arm) fits
# The alternation starts from the configured mounting (the header's rotation, already applied:
# identity here) unless the rotation the data say (Kabsch of the centred pairs, offset and lever
# arm ignored) is further from it than this: a breakout glued beside the Nano by hand is within a
# few degrees (sensors.MOUNT_MISALIGNMENT_SIGMA_DEG, 2 per axis), where 8 rounds from the
# configured one converge; a breakout mounted turned (90 degrees, upside down) is not, and from
# identity the lever arm takes up the rotation and the fit calls the mounting moved.
ROTATION_START_DEG = 15.0


@dataclass(frozen=True)
class HighgSettings:
    clip_guard: int = CLIP_GUARD
    min_pairs: int = MIN_PAIRS
    misaligned_noise_ratio: float = MISALIGNED_NOISE_RATIO
    residual_chunks: int = RESIDUAL_CHUNKS
    misaligned_floor_g: float = MISALIGNED_FLOOR_G
    scale_sigma: float = SCALE_SIGMA
    scale_z: float = SCALE_Z
    near_range: float = NEAR_RANGE
    align_rounds: int = ALIGN_ROUNDS
    rotation_start_deg: float = ROTATION_START_DEG
    imu_lsb_g: float = 1e-3  # the least noise each part can have is its LSB / sqrt(12)
    highg_lsb_g: float = 0.049


DEFAULT_SETTINGS = HighgSettings()


@dataclass
class HighgAlignment:
    matrix: np.ndarray  # (3, 3) rotation A: imu ~= A @ highg + offset - lever(gyro) / g0
    offset_g: np.ndarray  # (3,)
    lever_arm_m: np.ndarray  # (3,) the add-on's position relative to the IMU, IMU frame
    rotation: np.ndarray  # (3, 3) the rotation part of A: highg frame -> IMU frame
    rotation_deg: float  # angle of that rotation (the mounting misalignment)
    residual_g: float  # RMS per axis of imu - (A @ highg + offset) over the fitted samples
    pairs: int
    misaligned: bool

    def apply(self, highg_g: np.ndarray, rigid_g: np.ndarray) -> np.ndarray:
        """The add-on's samples as the IMU would read them (its frame, scale and point).
        `rigid_g`: (N, 3, 3) rigid_body_matrices / g0."""
        return highg_g @ self.matrix.T + self.offset_g - np.einsum("nij,j->ni", rigid_g, self.lever_arm_m)


def rigid_body_matrices(gyro_rps: np.ndarray, time_s: np.ndarray) -> np.ndarray:
    """([w]x^2 + [w']x) per sample, rad^2/s^2: the extra specific force at lever arm r is M @ r."""
    w = np.asarray(gyro_rps, dtype=float)
    dw = np.gradient(w, time_s, axis=0)

    def skew(v):
        z = np.zeros(len(v))
        return np.stack((np.stack((z, -v[:, 2], v[:, 1]), -1), np.stack((v[:, 2], z, -v[:, 0]), -1),
                         np.stack((-v[:, 1], v[:, 0], z), -1)), -2)

    sw = skew(w)
    return sw @ sw + skew(dw)


def _dilate(mask: np.ndarray, width: int) -> np.ndarray:
    out = mask.copy()
    for shift in range(1, width + 1):
        out[shift:] |= mask[:-shift]
        out[:-shift] |= mask[shift:]
    return out


def _polar_rotation(matrix: np.ndarray) -> np.ndarray:
    u, _, vt = np.linalg.svd(matrix)
    d = np.sign(np.linalg.det(u @ vt))
    return u @ np.diag([1.0, 1.0, d]) @ vt


def _angle_deg(rotation: np.ndarray) -> float:
    return float(np.degrees(np.arccos(np.clip((np.trace(rotation) - 1.0) / 2.0, -1.0, 1.0))))


def data_rotation(imu_g: np.ndarray, highg_g: np.ndarray) -> np.ndarray:
    """The rotation that best maps the add-on's rows onto the IMU's, offsets removed (Kabsch of
    the centred pairs; the lever arm's few g against the +-16 g swing are left in)."""
    u, _, vt = np.linalg.svd((imu_g - imu_g.mean(axis=0)).T @ (highg_g - highg_g.mean(axis=0)))
    return u @ np.diag([1.0, 1.0, np.sign(np.linalg.det(u @ vt))]) @ vt


def align(imu_g: np.ndarray, highg_g: np.ndarray, usable: np.ndarray, still_noise_g: float,
          rigid_g: np.ndarray, cfg: HighgSettings = DEFAULT_SETTINGS) -> HighgAlignment | None:
    """Fit on the `usable` rows (IMU unclipped, high-g in range). None: too few pairs.
    imu_k = R h_k + c - rigid_k r with R a rotation: given R, (c, r) is linear least squares;
    given (c, r), R is Kabsch (SVD) between h and imu - c + rigid r. A few rounds from R = I.
    R is kept a rotation: a free scale would trade against r (for a wrist turning about one
    pivot, the centripetal force is itself ~ rigid @ arm), so the add-on's scale and offset are
    its bench calibration (firmware README) and c takes only what is left of the offset.
    The start is R = I (the configured mounting) unless the data's rotation is more than
    `rotation_start_deg` from it (ROTATION_START_DEG): then that rotation."""
    rows = np.flatnonzero(usable)
    if len(rows) < cfg.min_pairs:
        return None
    n = len(rows)
    h, imu, rig = highg_g[rows], imu_g[rows], rigid_g[rows]
    design = np.zeros((n, 3, 6))
    design[:, :, :3] = np.eye(3)
    design[:, :, 3:] = -rig
    flat = design.reshape(3 * n, 6)
    # The design does not change between rounds, only the target: its least-squares solver
    # (the pseudo-inverse, 6 x 3n) is formed once instead of one SVD per round.
    least_squares = np.linalg.pinv(flat)
    matrix = np.eye(3)
    start = data_rotation(imu, h)
    if _angle_deg(start) > cfg.rotation_start_deg:
        matrix = start
    for _ in range(cfg.align_rounds):
        theta = least_squares @ (imu - h @ matrix.T).reshape(-1)
        target = imu - (design @ theta)  # what R h should be
        u, _, vt = np.linalg.svd(target.T @ h)
        matrix = u @ np.diag([1.0, 1.0, np.sign(np.linalg.det(u @ vt))]) @ vt
    offset, lever = theta[:3], theta[3:]
    resid = imu - h @ matrix.T - (design @ theta)
    per_row = np.sum(resid**2, axis=1) / 3.0
    residual = float(np.sqrt(np.mean(per_row)))
    worst = max(float(np.sqrt(np.mean(c))) for c in np.array_split(per_row, cfg.residual_chunks))
    rotation = _polar_rotation(matrix)
    angle = _angle_deg(rotation)
    limit = max(cfg.misaligned_floor_g, cfg.misaligned_noise_ratio * still_noise_g)
    return HighgAlignment(matrix, offset, lever, rotation, angle, residual, len(rows), worst > limit)


@dataclass
class Fused:
    accel_g: np.ndarray  # (N, 3) the measurement the pipeline integrates
    sigma_g: np.ndarray  # (N, 3) one-sigma noise of each fused sample
    taken: np.ndarray  # (N, 3) True where the high-g part alone is the measurement
    alignment: HighgAlignment
    sigma_imu_g: float  # each part's noise on the opening still (the high-g one after alignment)
    sigma_highg_g: float


def still_sigma(values_g: np.ndarray, floor_g: float) -> float:
    return max(floor_g, float(np.mean(np.std(values_g, axis=0)))) if len(values_g) >= 3 else floor_g


def fuse(imu_g, highg_g, imu_clip_mask, first_still: slice, highg_range_g: float, gyro_rps, time_s,
         cfg: HighgSettings = DEFAULT_SETTINGS) -> Fused | None:
    """The fused accelerometer, or None when the add-on cannot be used (too few pairs, or it
    clipped itself). A misaligned fit is returned with `alignment.misaligned` set; the caller
    decides (the pipeline then keeps the IMU alone)."""
    imu_lsb_g, highg_lsb_g = cfg.imu_lsb_g, cfg.highg_lsb_g
    # Rows the add-on did not record (NaN: outside the window the device keeps, SPEC 4.5 and
    # frames/highg.py) are neither fitted nor fused: the IMU alone there.
    covered = np.all(np.isfinite(highg_g), axis=1)
    highg_g = np.where(covered[:, None], highg_g, 0.0)
    highg_clipped = np.any(np.abs(highg_g) >= cfg.near_range * highg_range_g, axis=1)
    if np.any(highg_clipped & imu_clip_mask.any(axis=1)):
        return None  # beyond the add-on's range too: nothing measured the peak
    taken = _dilate(imu_clip_mask, cfg.clip_guard)
    if np.any(taken.any(axis=1) & ~covered):
        return None  # the add-on did not record where the IMU clipped: nothing measured it
    usable = ~taken.any(axis=1) & ~highg_clipped & covered
    still_rows = np.arange(len(imu_g))[first_still]
    highg_still = still_rows[covered[still_rows]]
    # Quantisation is the least noise a part can have (LSB / sqrt(12)).
    sigma_imu = still_sigma(imu_g[first_still], imu_lsb_g / np.sqrt(12.0))
    raw_highg_sigma = still_sigma(highg_g[highg_still], highg_lsb_g / np.sqrt(12.0))
    rigid_g = rigid_body_matrices(gyro_rps, time_s) / G0
    alignment = align(imu_g, highg_g, usable, float(np.hypot(sigma_imu, raw_highg_sigma)), rigid_g, cfg)
    if alignment is None:
        return None
    highg_imu = alignment.apply(highg_g, rigid_g)
    sigma_h = still_sigma(highg_imu[highg_still], highg_lsb_g / np.sqrt(12.0))
    w_imu = sigma_h**2 / (sigma_h**2 + sigma_imu**2)
    blended = w_imu * imu_g + (1.0 - w_imu) * highg_imu
    blended = np.where(covered[:, None], blended, imu_g)
    fused = np.where(taken, highg_imu, blended)
    sigma_blend = np.where(covered[:, None], sigma_imu * sigma_h / np.hypot(sigma_imu, sigma_h), sigma_imu)
    sigma = np.where(taken, sigma_h, sigma_blend)
    return Fused(fused, sigma, taken, alignment, sigma_imu, sigma_h)


def noise_half_width_mps(fused: Fused, moving: np.ndarray, period_s: float, z: float, g0: float) -> float:
    """The fused measurement's white noise integrated over the motion (a random walk), plus what
    the alignment could not explain beyond the noise, as a bias on the high-g-only samples."""
    var = float(np.sum(np.mean(fused.sigma_g[moving] ** 2, axis=1)))
    random_walk = z * g0 * period_s * np.sqrt(var)
    noise_only = fused.sigma_imu_g**2 + fused.sigma_highg_g**2  # what the residual holds when aligned
    systematic_g = np.sqrt(max(0.0, fused.alignment.residual_g**2 - noise_only))
    taken_s = float(np.count_nonzero(fused.taken.any(axis=1) & moving) * period_s)
    return float(random_walk + g0 * systematic_g * taken_s)


def scale_doubt_mps(fused: Fused, peak_mps: float, rot, time_s, still, velocity,
                    cfg: HighgSettings = DEFAULT_SETTINGS) -> tuple[float, float]:
    """(down, up) m/s the peak may move because the add-on's sensitivity is known only to
    SCALE_SIGMA per axis: each axis's effect where the add-on alone measured, by integration,
    combined in quadrature (independent axes), times SCALE_Z."""
    from .interval import _peak_with

    rows = np.flatnonzero(fused.taken.any(axis=1))
    down2 = up2 = 0.0
    for axis in range(3):
        col = np.zeros((len(rows), 3))
        col[:, axis] = np.where(fused.taken[rows, axis], fused.accel_g[rows, axis], 0.0) * cfg.scale_sigma
        if len(rows) == 0 or not col.any():
            continue
        peaks = [_peak_with(sign * col, rows, rot, time_s, still, velocity) for sign in (-1.0, 1.0)]
        down2 += max(0.0, peak_mps - min(peaks)) ** 2
        up2 += max(0.0, max(peaks) - peak_mps) ** 2
    return cfg.scale_z * float(np.sqrt(down2)), cfg.scale_z * float(np.sqrt(up2))


@dataclass(frozen=True)
class HighgFusion:
    """The reconstruction strategy that measures instead of modelling: the add-on's samples,
    aligned, where the IMU clipped. Runs before the orientation (it needs none; the orientation
    then levels on the fused force). None: no add-on, too few pairs, or it clipped too. A fit
    that finds the mounting moved is returned with `diagnostics.fused.alignment.misaligned`: the
    policy decides (it keeps the IMU alone and flags `highg_misaligned`)."""

    settings: HighgSettings = field(default_factory=HighgSettings)
    name: str = "highg_fusion"

    def reconstruct(self, capture, clip, base=None):
        from .reconstruction import Reconstruction

        if capture.highg_g is None:
            return None
        found = fuse(capture.accel_g, capture.highg_g, clip.mask, capture.first_still, capture.highg_range_g,
                     capture.gyro_rps, capture.time_s, self.settings)
        if found is None:
            return None
        out = Reconstruction(self.name, found.accel_g)
        out.diagnostics.fused = found
        return out
