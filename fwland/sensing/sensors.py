"""Simulated sensors between the true flight (a Trace) and the estimators (SPEC 5.2, 5.3, 6).

Pure and seeded: every random number comes from :func:`fwland.core.seeding.rng` keyed by
``(seed, airframe, scenario, draw_index, stream)`` with one stream per noise source
(:data:`STREAMS`), so changing one noise (say the IMU's) never changes another (the pitot's).
Noise is drawn as standard normals and then scaled, so a noise level of zero consumes the
stream exactly like a non-zero one.

Models (ours, stated):

- Pitot: the differential pressure is the dynamic pressure of the airflow component along the
  pitot axis (body x), ``u = V cos(alpha) cos(beta)``, with the sign kept for reverse flow:
  ``dp = 0.5 * rho * u * |u|``. (For forward flow this is ``0.5 rho (V cos a cos b)^2``; flow from
  behind, e.g. tailwind on a parked plane, reads negative, which PX4 passes through as a negative
  airspeed, SPEC 5.1.) Then per-run offset (the residual after PX4's calibration), white noise
  per sample, quantisation to the sensor's count and clipping to its range, at the sensor's
  sample rate. Truth is linearly interpolated onto the sample times.
- ``ms4525`` samples at 200 Hz with 4.6 Pa raw noise (SPEC 5.2), so a 50 ms PX4 window averages
  10 samples to 1.46 Pa, close to the 1.4 Pa "filtered" figure of SPEC 5.2 (sigma_IAS 1.37 m/s
  vs SPEC's 1.35 m/s). ``sdp33`` (20 counts/Pa) samples at 100 Hz with 0.2 Pa raw noise
  (0.09 Pa per window, sigma_IAS 0.34 m/s). ``ideal``: no noise, offset or quantisation.
- Faults: ``ok``; ``no_sensor`` (no samples at all: NaN, the invalid path); ``blocked`` (from the
  fault start the true dp freezes and decays to zero with ``blocked_tau_s``, the total port
  leaking to static; ``inf`` = frozen; offset and noise remain and the sensor stays "valid");
  ``dropout`` (no samples for ``fault_duration_s``; the estimators flag invalid after 1 s);
  ``offset`` (an extra uncalibrated offset of ``fault_offset_pa`` for the whole run).
- IMU: body specific force + per-run residual bias + white noise per trace sample, then PX4's
  2nd-order Butterworth low-pass at 30 Hz (IMU_ACCEL_CUTOFF, SPEC 6), initialised at steady
  state on the first sample. Gyro: truth + per-run bias + white noise (not filtered).
- Velocity estimate: truth + per-axis first-order Gauss-Markov error (std
  ``velocity_noise_m_s``, correlation time ``velocity_noise_tau_s``, SPEC 6 "GNSS-grade");
  GNSS loss flags horizontal velocity invalid for its duration (values keep their noise; the
  dead-reckoning drift of a real EKF is not modelled).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from fwland.core import seeding
from fwland.core.errors import FwlandError
from fwland.core.trace import Trace

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]

#: Standard gravity (m/s^2).
G_M_S2 = 9.80665
#: PX4 IMU_ACCEL_CUTOFF default, Hz (SPEC 6).
IMU_ACCEL_CUTOFF_HZ = 30.0
#: Seeded stream names, one per independent noise source.
STREAMS: tuple[str, ...] = ("pitot", "pitot_offset", "imu_accel", "imu_gyro", "velocity", "faults")

AIRSPEED_SENSORS: tuple[str, ...] = ("ms4525", "sdp33", "ideal")
FAULTS: tuple[str, ...] = ("ok", "no_sensor", "blocked", "dropout", "offset")


@dataclass(frozen=True)
class PitotPreset:
    """Facts of one differential-pressure sensor (SPEC 5.2)."""

    name: str
    sample_rate_hz: float
    noise_pa: float  # raw white noise per sample (1 sigma)
    resolution_pa: float  # one count; 0 = no quantisation
    offset_sigma_pa: float  # per-run residual offset after calibration (1 sigma)
    range_pa: float  # +- full scale


PITOT_PRESETS: dict[str, PitotPreset] = {
    # MS4525DO +-1 psi, 14 bit: 1 count = 1.05 Pa, raw sigma 4.6 Pa, offsets of several Pa.
    "ms4525": PitotPreset("ms4525", 200.0, 4.6, 1.05, 2.0, 6894.76),
    # SDP33: 20 counts/Pa, noise 0.1-0.2 Pa, offset 0.1-0.2 Pa, +-500 Pa.
    "sdp33": PitotPreset("sdp33", 100.0, 0.2, 1.0 / 20.0, 0.15, 500.0),
    "ideal": PitotPreset("ideal", 200.0, 0.0, 0.0, 0.0, math.inf),
}


def _check_choice(what: str, value: str, valid: tuple[str, ...]) -> None:
    if value not in valid:
        hint = ""
        if what == "fault" and value == "none":
            hint = " ('none' is ambiguous: 'ok' = working sensor, 'no_sensor' = no airspeed sensor)"
        raise FwlandError(f"unknown {what} {value!r}; valid: {', '.join(valid)}{hint}")


@dataclass(frozen=True)
class SensorConfig:
    """Sensor settings a sweep can vary (all SI). ``None`` start times are drawn (stream
    ``faults``) uniformly over the trace's airborne span (the whole trace if never airborne)."""

    airspeed_sensor: str = "ms4525"
    fault: str = "ok"
    fault_start_s: float | None = None  # blocked / dropout start
    fault_duration_s: float = 5.0  # dropout length
    fault_offset_pa: float = 30.0  # extra offset of the "offset" fault
    blocked_tau_s: float = 10.0  # decay of the trapped pressure; math.inf = frozen
    pitot_offset_pa: float | None = None  # None: drawn from the preset's offset sigma
    pitot_noise_pa: float | None = None  # None: the preset's raw noise
    velocity_noise_m_s: float = 0.1
    velocity_noise_tau_s: float = 1.0
    gnss_loss: bool = False
    gnss_loss_start_s: float | None = None
    gnss_loss_duration_s: float = 10.0
    accel_noise_m_s2: float = 0.05  # per trace sample, before the 30 Hz low-pass
    accel_bias_m_s2: float = 0.05  # per-axis sigma of the per-run residual bias
    gyro_noise_rad_s: float = 0.001
    gyro_bias_rad_s: float = 0.0005

    def __post_init__(self) -> None:
        _check_choice("airspeed sensor", self.airspeed_sensor, AIRSPEED_SENSORS)
        _check_choice("fault", self.fault, FAULTS)
        for name in (
            "fault_duration_s",
            "fault_offset_pa",
            "blocked_tau_s",
            "velocity_noise_m_s",
            "velocity_noise_tau_s",
            "gnss_loss_duration_s",
            "accel_noise_m_s2",
            "accel_bias_m_s2",
            "gyro_noise_rad_s",
            "gyro_bias_rad_s",
        ):
            v = getattr(self, name)
            if not v >= 0:
                raise FwlandError(f"SensorConfig.{name} must be >= 0, got {v!r}")
        if self.pitot_noise_pa is not None and not self.pitot_noise_pa >= 0:
            raise FwlandError(
                f"SensorConfig.pitot_noise_pa must be >= 0, got {self.pitot_noise_pa}"
            )

    @property
    def preset(self) -> PitotPreset:
        """The pitot preset named by ``airspeed_sensor``."""
        return PITOT_PRESETS[self.airspeed_sensor]

    @property
    def pitot_raw_noise_pa(self) -> float:
        """Raw per-sample pressure noise (Pa): the override or the preset's."""
        return self.preset.noise_pa if self.pitot_noise_pa is None else self.pitot_noise_pa

    def window_noise_pa(self, window_s: float) -> float:
        """Noise (Pa, 1 sigma) of a ``window_s`` average of samples, incl. quantisation."""
        p = self.preset
        n = max(1, round(window_s * p.sample_rate_hz))
        var = self.pitot_raw_noise_pa**2 + p.resolution_pa**2 / 12.0
        return math.sqrt(var / n)


def stream_keys(trace: Trace) -> tuple[str, str, int]:
    """``(airframe, scenario, draw_index)`` from the trace meta (synthetic traces: defaults)."""
    m = trace.meta
    return (
        str(m.get("airframe", "synthetic")),
        str(m.get("scenario", "synthetic")),
        int(m.get("draw_index", 0)),
    )


def meta_flag(meta: Mapping[str, Any], name: str) -> bool:
    """A boolean from the trace meta, looked up at top level, then under ``values``."""
    if name in meta:
        return bool(meta[name])
    values = meta.get("values", {})
    return bool(values.get(name, False)) if isinstance(values, Mapping) else False


def _stream(seed: int, trace: Trace, name: str) -> np.random.Generator:
    assert name in STREAMS, name
    return seeding.rng(seed, *stream_keys(trace), name)


def _airborne_span(trace: Trace) -> tuple[float, float]:
    idx = np.flatnonzero(trace.airborne)
    if idx.size == 0:
        return float(trace.t_s[0]), float(trace.t_s[-1])
    return float(trace.t_s[idx[0]]), float(trace.t_s[idx[-1]])


@dataclass(frozen=True)
class FaultTimes:
    """Resolved start times (s) of the airspeed fault and the GNSS loss."""

    fault_start_s: float
    gnss_loss_start_s: float


def fault_times(trace: Trace, sensor: SensorConfig, *, seed: int) -> FaultTimes:
    """Resolve ``None`` start times with two uniform draws of the ``faults`` stream."""
    u = _stream(seed, trace, "faults").random(2)
    a, b = _airborne_span(trace)
    fs = sensor.fault_start_s if sensor.fault_start_s is not None else a + u[0] * (b - a)
    gs = sensor.gnss_loss_start_s if sensor.gnss_loss_start_s is not None else a + u[1] * (b - a)
    return FaultTimes(float(fs), float(gs))


@dataclass(frozen=True)
class PitotSamples:
    """Differential-pressure samples. ``present`` False means no sensor (arrays empty)."""

    t_s: FloatArray  # (m,) sample times actually delivered
    dp_pa: FloatArray  # (m,) measured differential pressure
    rho_kg_m3: FloatArray  # (m,) air density at the sample (from the baro, assumed exact)
    present: bool


def pitot_axis_airspeed(trace: Trace) -> FloatArray:
    """Airflow along the pitot (body x) axis, ``V cos(alpha) cos(beta)`` (m/s), shape (n,)."""
    a = np.nan_to_num(trace.alpha_rad)
    b = np.nan_to_num(trace.beta_rad)
    return np.asarray(trace.airspeed_true_m_s * np.cos(a) * np.cos(b), dtype=np.float64)


def simulate_pitot(trace: Trace, sensor: SensorConfig, *, seed: int) -> PitotSamples:
    """Sample the pitot over the trace (module docstring for the model and faults)."""
    empty = np.zeros(0)
    if sensor.fault == "no_sensor":
        return PitotSamples(empty, empty, empty, present=False)
    p = sensor.preset
    t0, t1 = float(trace.t_s[0]), float(trace.t_s[-1])
    m = math.floor((t1 - t0) * p.sample_rate_hz + 1e-9) + 1
    t = t0 + np.arange(m) / p.sample_rate_hz
    u = np.interp(t, trace.t_s, pitot_axis_airspeed(trace))
    rho = np.interp(t, trace.t_s, trace.air_density_kg_m3)
    dp_true = 0.5 * rho * u * np.abs(u)
    ft = fault_times(trace, sensor, seed=seed)
    if sensor.fault == "blocked":
        dp_true = _blocked(t, dp_true, ft.fault_start_s, sensor.blocked_tau_s)
    offset = sensor.pitot_offset_pa
    if offset is None:
        offset = p.offset_sigma_pa * float(_stream(seed, trace, "pitot_offset").standard_normal())
    if sensor.fault == "offset":
        offset += sensor.fault_offset_pa
    noise = sensor.pitot_raw_noise_pa * _stream(seed, trace, "pitot").standard_normal(m)
    dp = dp_true + offset + noise
    if p.resolution_pa > 0:
        dp = np.round(dp / p.resolution_pa) * p.resolution_pa
    dp = np.clip(dp, -p.range_pa, p.range_pa)
    keep = np.ones(m, dtype=bool)
    if sensor.fault == "dropout":
        keep = ~((t >= ft.fault_start_s) & (t < ft.fault_start_s + sensor.fault_duration_s))
    return PitotSamples(t[keep], dp[keep], rho[keep], present=True)


def _blocked(t: FloatArray, dp_true: FloatArray, t_block_s: float, tau_s: float) -> FloatArray:
    after = t >= t_block_s
    if not after.any():
        return dp_true
    k = int(np.argmax(after))
    trapped = dp_true[k]
    decay = (
        np.ones(int(after.sum()))
        if math.isinf(tau_s)
        else np.exp(-(t[after] - t[k]) / max(tau_s, 1e-9))
    )
    out = dp_true.copy()
    out[after] = trapped * decay
    return out


@dataclass(frozen=True)
class ImuSamples:
    """IMU at the trace's sample times: low-passed specific force and gyro, FRD body axes."""

    t_s: FloatArray
    f_x_m_s2: FloatArray
    f_y_m_s2: FloatArray
    f_z_m_s2: FloatArray
    p_rad_s: FloatArray
    q_rad_s: FloatArray
    r_rad_s: FloatArray


def simulate_imu(trace: Trace, sensor: SensorConfig, *, seed: int) -> ImuSamples:
    """IMU specific force (bias, noise, 30 Hz low-pass) and gyro (bias, noise)."""
    n = trace.n
    fs_hz = 1.0 / trace.dt_s if n > 1 else 100.0
    ga = _stream(seed, trace, "imu_accel")
    a_bias = sensor.accel_bias_m_s2 * ga.standard_normal(3)
    a_noise = sensor.accel_noise_m_s2 * ga.standard_normal((3, n))
    gg = _stream(seed, trace, "imu_gyro")
    w_bias = sensor.gyro_bias_rad_s * gg.standard_normal(3)
    w_noise = sensor.gyro_noise_rad_s * gg.standard_normal((3, n))
    h = butterworth2_impulse(IMU_ACCEL_CUTOFF_HZ, fs_hz)
    f = [
        fir_steady(np.asarray(c) + a_bias[i] + a_noise[i], h)
        for i, c in enumerate((trace.f_x_m_s2, trace.f_y_m_s2, trace.f_z_m_s2))
    ]
    w = [
        np.asarray(c) + w_bias[i] + w_noise[i]
        for i, c in enumerate((trace.p_rad_s, trace.q_rad_s, trace.r_rad_s))
    ]
    return ImuSamples(np.asarray(trace.t_s), f[0], f[1], f[2], w[0], w[1], w[2])


def butterworth2_impulse(cutoff_hz: float, fs_hz: float) -> FloatArray:
    """Impulse response of PX4's LowPassFilter2p (2nd-order Butterworth), truncated where it
    has decayed below 1e-16; ``[1.0]`` (pass-through) when the cutoff is not below Nyquist."""
    if cutoff_hz <= 0 or cutoff_hz >= 0.5 * fs_hz:
        return np.ones(1)
    ohm = math.tan(math.pi * cutoff_hz / fs_hz)
    c = 1.0 + 2.0 * math.cos(math.pi / 4.0) * ohm + ohm * ohm
    b0 = ohm * ohm / c
    b1, b2 = 2.0 * b0, b0
    a1 = 2.0 * (ohm * ohm - 1.0) / c
    a2 = (1.0 - 2.0 * math.cos(math.pi / 4.0) * ohm + ohm * ohm) / c
    h: list[float] = []
    x1 = x2 = y1 = y2 = 0.0
    for k in range(4096):
        x = 1.0 if k == 0 else 0.0
        y = b0 * x + b1 * x1 + b2 * x2 - a1 * y1 - a2 * y2
        h.append(y)
        x2, x1, y2, y1 = x1, x, y1, y
        if k > 8 and abs(y) < 1e-16 and abs(y2) < 1e-16:
            break
    return np.asarray(h)


def fir_steady(x: FloatArray, h: FloatArray) -> FloatArray:
    """Filter ``x`` with impulse response ``h``, starting at steady state on ``x[0]``."""
    if h.size == 1:
        return np.asarray(x * h[0], dtype=np.float64)
    L = h.size
    xp = np.concatenate([np.full(L, x[0]), x])
    return np.convolve(xp, h)[L : L + x.size]


def ar1(white: FloatArray, phi: float) -> FloatArray:
    """``e[k] = phi*e[k-1] + white[k]`` along the last axis with ``e[-1] = 0`` (vectorised in
    blocks so that ``phi**-L`` stays tame)."""
    if phi <= 0.0:
        return np.array(white, dtype=np.float64)
    n = white.shape[-1]
    L = max(1, min(512, int(5.0 / -math.log(phi)))) if phi < 1.0 else 512
    nb = -(-n // L)
    pad = np.zeros((*white.shape[:-1], nb * L))
    pad[..., :n] = white
    blocks = pad.reshape(*white.shape[:-1], nb, L)
    j = np.arange(L)
    forced = np.cumsum(blocks * phi ** (-j), axis=-1) * phi**j  # zero-state response per block
    out = np.empty_like(blocks)
    carry = np.zeros(white.shape[:-1])
    decay = phi ** (j + 1)
    for b in range(nb):
        out[..., b, :] = forced[..., b, :] + carry[..., None] * decay
        carry = out[..., b, -1]
    return out.reshape(*white.shape[:-1], nb * L)[..., :n]


@dataclass(frozen=True)
class VelocityEstimate:
    """Estimated NED velocity at the trace's sample times, with horizontal validity."""

    v_north_m_s: FloatArray
    v_east_m_s: FloatArray
    v_down_m_s: FloatArray
    v_xy_valid: BoolArray


def simulate_velocity(trace: Trace, sensor: SensorConfig, *, seed: int) -> VelocityEstimate:
    """Truth + Gauss-Markov error per axis; GNSS loss flags horizontal velocity invalid."""
    n = trace.n
    dt = trace.dt_s if n > 1 else 0.01
    white = _stream(seed, trace, "velocity").standard_normal((3, n))
    tau = sensor.velocity_noise_tau_s
    phi = math.exp(-dt / tau) if tau > 0 else 0.0
    drive = white * math.sqrt(1.0 - phi * phi)
    drive[:, 0] = white[:, 0]  # start in the stationary distribution
    err = sensor.velocity_noise_m_s * ar1(drive, phi)
    valid = np.ones(n, dtype=bool)
    if sensor.gnss_loss:
        gs = fault_times(trace, sensor, seed=seed).gnss_loss_start_s
        valid = ~((trace.t_s >= gs) & (trace.t_s < gs + sensor.gnss_loss_duration_s))
    return VelocityEstimate(
        trace.v_north_m_s + err[0], trace.v_east_m_s + err[1], trace.v_down_m_s + err[2], valid
    )
