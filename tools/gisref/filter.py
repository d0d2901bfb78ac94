"""The flight filter, epoch by epoch (docs/design.md §3; the step order in README.md,
"The filter, step by step"). Same inputs, configuration keys, statuses and outputs as
the C library (firmware/include/gis/gis_filter.h)."""
import configparser
import math
from dataclasses import dataclass, field as dc_field, fields

import numpy as np

from . import ins, model
from .field import OMEGA_EARTH, platform_field

OK, ERR_NULL, ERR_NONFINITE, ERR_TIME, ERR_RANGE, ERR_CONFIG, ERR_NOT_INITIALISED, ERR_NUMERIC = range(8)
FLAG_GNSS, FLAG_UPDATED, FLAG_GATED, FLAG_REFUSED, FLAG_FORCED, FLAG_INIT, FLAG_SKIPPED = (1, 2, 4, 8, 16, 32, 64)

MAX_F, MAX_W, MAX_DW = 100.0, 0.01, 1e-3
MIN_R, MAX_R, MAX_RDOT, MAX_RDDOT = 6.0e6, 6.6e6, 500.0, 100.0
MAX_RADIUS_SIGMA = 1000.0
DT_MAX_LIMIT = 16.0
DW_LOWPASS_TAU_S = 2.0


@dataclass
class Config:
    """The filter's configuration: the keys of the C library's gis_config and of the INI files
    (host/io/filter_config.h), with the defaults of the paper's experiment (docs/design.md §5).
    Sensor σ are per sample, whatever the rate.

    Attributes
    ----------
    scheme : {"dalembert-2d", "radius-3d"}
    accel_h_sigma, accel_v_sigma : float
        m/s², white errors of f1 f2 and of f3.
    gyro_sigma : float
        rad/s, of each gyro.
    radius_sigma, rdot_sigma, rddot_sigma : float
        m, m/s, m/s², the GNSS radius and its derivatives.
    radius_gm_sigma, radius_gm_tau : float
        m and s, the correlated GNSS radius error (docs/design.md §3a; σ 0: none).
    anomaly_model : {"random_walk", "gauss_markov", "second_order"}
        How g evolves along track, with its parameters g3_psd_per_m ((m/s²)²/m), g3_sigma
        (m/s²), g3_corr_length (m), g3_slope_psd_per_m3 ((m/s²)²/m³) and the initial σ.
    estimate_g12 : int
        1: g1 and g2 are states.
    gate_sigma, gate_max_rejects : float, int
        The innovation gate (σ) and the rejections in a row after which one update is forced.
    dt_max : float
        s, the longest accepted interval.
    align_s : float
        s, the start-up window of the level-platform alignment.
    var_floor, var_cap : numpy.ndarray
        Per-state variance floors and caps (state units squared).
    """
    scheme: str = "dalembert-2d"
    accel_h_sigma: float = 1e-3       # m/s^2
    accel_v_sigma: float = 1e-6       # m/s^2
    gyro_sigma: float = 0.001 * math.pi / 180.0 / 3600.0  # rad/s
    radius_sigma: float = 1.0         # m
    rdot_sigma: float = 0.01          # m/s
    rddot_sigma: float = 5e-4         # m/s^2
    radius_gm_sigma: float = 0.0      # m, correlated GNSS radius error (radius-3d; 0: none)
    radius_gm_tau: float = 300.0      # s, its correlation time
    anomaly_model: str = "random_walk"
    g3_psd_per_m: float = 7e-13       # (m/s^2)^2/m (firmware/src/gis_config.c says why)
    g3_sigma: float = 3e-4            # m/s^2
    g3_corr_length: float = 2e4       # m
    g3_sigma0: float = 1e-3           # m/s^2
    estimate_g12: int = 0
    g12_psd_per_m: float = 1e-11
    g12_sigma0: float = 1e-3
    f3_sigma0: float = 1e-6           # m/s^2
    f3_psd: float = 0.0               # (m/s^2)^2/s
    min_speed: float = 1.0            # m/s
    q_sigma0: float = 0.01            # m
    p_sigma0: float = 0.0             # m/s (0: from the gyro and radius spec)
    gate_sigma: float = 5.0
    gate_max_rejects: int = 200
    dt_max: float = 10.0              # s
    align_s: float = 60.0             # s
    g3_slope_psd_per_m3: float = 1e-20  # (m/s^2)^2/m^3, second-order model only
    g3_slope_sigma0: float = 1e-8       # (m/s^2)/m
    var_floor: np.ndarray = dc_field(default_factory=lambda: np.array([1e-10] * 3 + [1e-16] * 3 + [1e-20] * 4 + [1e-10, 0.0]))
    var_cap: np.ndarray = dc_field(default_factory=lambda: np.array([1e10] * 3 + [1e6] * 3 + [1.0] * 4 + [1e6, 1.0]))


SECTIONS = {
    "filter": ["scheme", "gate_sigma", "gate_max_rejects", "dt_max", "q_sigma0", "p_sigma0", "align_s"],
    "sensors": ["accel_h_sigma", "accel_v_sigma", "gyro_sigma", "radius_sigma", "rdot_sigma", "rddot_sigma",
                "radius_gm_sigma", "radius_gm_tau"],
    "anomaly": ["model", "g3_psd_per_m", "g3_sigma", "g3_corr_length", "g3_sigma0", "estimate_g12",
                "g3_slope_psd_per_m3", "g3_slope_sigma0",
                "g12_psd_per_m", "g12_sigma0", "f3_sigma0", "f3_psd", "min_speed"],
}


def load_config(path, cfg=None):
    """Apply an INI file of filter keys (sections filter, sensors, anomaly; README
    "Configuration") over a configuration.

    Parameters
    ----------
    path : str
    cfg : Config, optional
        The starting configuration (default: ``Config()``).

    Returns
    -------
    Config

    Raises
    ------
    ValueError
        On a key the C program does not know.
    """
    cfg = cfg or Config()
    cp = configparser.ConfigParser(inline_comment_prefixes=("#", ";"))
    cp.read(path)
    for sec in cp.sections():
        for key, value in cp.items(sec):
            if sec not in SECTIONS or key not in SECTIONS[sec]:
                raise ValueError(f"{path}: [{sec}] {key}: unknown key")
            name = "anomaly_model" if key == "model" else key
            cur = getattr(cfg, name)
            setattr(cfg, name, value if isinstance(cur, str) else type(cur)(float(value)))
    return cfg


def _finite(*v):
    return all(np.all(np.isfinite(x)) for x in v)


class Filter:
    """The flight filter, the numpy reference of the C library's gis_filter (the same inputs,
    statuses, flags and outputs; docs/design.md §3, the step order in README "The filter,
    step by step").

    Parameters
    ----------
    cfg : Config, optional
        Default: the paper's configuration.
    """
    def __init__(self, cfg=None):
        self.cfg = cfg or Config()
        self.restart()

    def restart(self):
        """Start again at the next GNSS epoch, as ``gis_filter_init`` on the same storage
        (the caller's answer to a time step beyond dt_max)."""
        self.initialised = False
        self.rejects = 0

    # -- helpers ----------------------------------------------------------------------------
    def _check(self, inp):
        if not _finite(inp["t"], inp["f"], inp["w"]) or (inp["has_dw"] and not _finite(inp["dw"])):
            return ERR_NONFINITE
        r_sigma = inp.get("r_sigma", 0.0)
        if inp["has_gnss"] and not _finite(inp["r"], inp["rdot"], inp["rddot"], inp["lat"], r_sigma):
            return ERR_NONFINITE
        if (np.any(np.abs(inp["f"]) > MAX_F) or np.any(np.abs(inp["w"]) > MAX_W)
                or (inp["has_dw"] and np.any(np.abs(inp["dw"]) > MAX_DW))):
            return ERR_RANGE
        if inp["has_gnss"] and not (MIN_R <= inp["r"] <= MAX_R and abs(inp["rdot"]) <= MAX_RDOT
                                    and abs(inp["rddot"]) <= MAX_RDDOT and abs(inp["lat"]) <= 0.5 * math.pi
                                    and 0.0 <= r_sigma <= MAX_RADIUS_SIGMA):
            return ERR_RANGE
        if self.initialised:
            dt = inp["t"] - self.t_prev
            if not (dt > 0.0) or dt > self.cfg.dt_max:
                return ERR_TIME
        elif not inp["has_gnss"]:
            return ERR_NOT_INITIALISED
        return OK

    def _ground_speed(self, w, r):
        ve = (w[1] - OMEGA_EARTH * self.cos_lat) * r
        vn = -w[0] * r
        return max(math.sqrt(ve * ve + vn * vn), self.cfg.min_speed)

    def _qp(self, w):
        """Corrected mechanisation in full 3D form (q, p)."""
        if self.cfg.scheme == "dalembert-2d":
            q1, q2, p1, p2 = self.ins
            return (np.array([q1, q2, self.r_vert]),
                    np.array([p1, p2, self.rdot_vert - w[1] * q1 + w[0] * q2]))
        return self.ins[:3].copy(), self.ins[3:].copy()

    def _balance_rddot(self, q, p, w, dw, f3):
        """r'' from eq. 2 set to zero, with the anomaly and f3 estimates."""
        g, _ = platform_field(q, self.sin_lat, self.cos_lat)
        return -model.dalembert_residual(q, p, w, dw, 0.0, f3 - self.x[model.F3], g[2] + self.x[model.G3])

    def _correct(self):
        """Closed loop: the mechanisation absorbs δq, δp; the amounts add to this epoch's
        correction (m, m/s, subtracted from q1 q2 q3 p1 p2 p3), as gis_filter_last_model's."""
        x = self.x
        self.correction = self.correction + x[0:6]
        if self.cfg.scheme == "dalembert-2d":
            self.ins = self.ins - x[[model.DQ1, model.DQ2, model.DP1, model.DP2]]
        else:
            self.ins = self.ins - x[0:6]
        x[0:6] = 0.0

    def _update(self, h, z, r, force):
        act = self.act
        ha = np.where(act, h, 0.0)
        u = np.where(act, self.P @ ha, 0.0)
        s = r + ha @ u
        y = z - ha @ self.x
        nis = y * y / s if (s > 0 and math.isfinite(s)) else -1.0
        if not (s > 0) or not math.isfinite(s) or not math.isfinite(y):
            return y, s, nis, "refused"
        if not force and self.cfg.gate_sigma > 0 and y * y > self.cfg.gate_sigma**2 * s:
            return y, s, nis, "gated"
        k = np.where(act, u / s, 0.0)
        if np.any(act & (np.diag(self.P) - k * u < 0.0)):
            return y, s, nis, "refused"
        mask = np.outer(act, act)
        # P - K u^T with the optimal gain (docs/design.md §3), formed on the upper triangle
        # and mirrored, as the library does
        newp = np.triu(self.P - np.outer(k, u))
        newp = newp + np.triu(newp, 1).T
        self.P = np.where(mask, newp, self.P)
        self.x = np.where(act, self.x + k * y, self.x)
        return y, s, nis, "accepted"

    def _start(self, inp):
        cfg = self.cfg
        w, r = inp["w"], inp["r"]
        self.sin_lat, self.cos_lat = math.sin(inp["lat"]), math.cos(inp["lat"])
        if cfg.scheme == "dalembert-2d":
            self.ins = np.array([0.0, 0.0, w[1] * r, -w[0] * r])
        else:
            self.ins = np.array([0.0, 0.0, r, w[1] * r, -w[0] * r, inp["rdot"]])
        self.r_vert, self.rdot_vert, self.rddot_vert = r, inp["rdot"], inp["rddot"]
        self.w_prev = np.array(w, dtype=float)
        self.dw_est = np.array(inp["dw"], dtype=float) if inp["has_dw"] else np.zeros(3)
        p_sigma = cfg.p_sigma0
        if not p_sigma > 0:
            p_sigma = max(math.hypot(cfg.gyro_sigma * r, math.hypot(w[0], w[1]) * cfg.radius_sigma), 1e-6)
        self.act = model.active_states(cfg.scheme, cfg.estimate_g12, cfg.radius_gm_sigma,
                                       cfg.anomaly_model == "second_order")
        self.x = np.zeros(model.NX)
        d = np.zeros(model.NX)
        d[[model.DQ1, model.DQ2]] = cfg.q_sigma0**2
        d[[model.DP1, model.DP2]] = p_sigma**2
        if cfg.scheme == "radius-3d":
            r_sigma = inp.get("r_sigma", 0.0)
            d[model.DQ3] = (r_sigma if r_sigma > 0 else cfg.radius_sigma)**2
            d[model.DP3] = cfg.rdot_sigma**2
        if self.act[model.EG]:
            d[model.EG] = cfg.radius_gm_sigma**2
        if cfg.estimate_g12:
            d[[model.G1, model.G2]] = cfg.g12_sigma0**2
        d[model.G3] = cfg.g3_sigma0**2
        d[model.F3] = cfg.f3_sigma0**2
        if self.act[model.G3S]:
            d[model.G3S] = cfg.g3_slope_sigma0**2
        self.P = np.diag(d)
        self.speed = self._ground_speed(w, r)
        self.rejects = 0
        self.t_start = inp["t"]
        self.initialised = True
        self.prev = ins.Sample(inp["f"], w, r, inp["rdot"], self.sin_lat, self.cos_lat)

    def _mechanise(self, inp, dw, dt):
        if inp["has_gnss"]:
            self.sin_lat, self.cos_lat = math.sin(inp["lat"]), math.cos(inp["lat"])
        f, w = inp["f"], inp["w"]
        if self.cfg.scheme == "dalembert-2d":
            if inp["has_gnss"]:
                r, rdot = inp["r"], inp["rdot"]
            else:
                # r'' linear over the step between the previous balance and the balance at
                # the predicted radius with this epoch's F3 and w
                a0 = self.rddot_vert
                q = np.array([self.ins[0], self.ins[1], self.r_vert + self.rdot_vert * dt + 0.5 * a0 * dt * dt])
                a1 = self._balance_rddot(q, self.ins[2:4], w, dw, f[2])
                r = self.r_vert + self.rdot_vert * dt + (2.0 * a0 + a1) * dt * dt / 6.0
                rdot = self.rdot_vert + 0.5 * (a0 + a1) * dt
            b = ins.Sample(f, w, r, rdot, self.sin_lat, self.cos_lat)
            self.ins = ins.propagate(ins.rate_2d, self.ins, self.prev, b, dt)
            self.r_vert, self.rdot_vert = r, rdot
        else:
            r = inp["r"] if inp["has_gnss"] else self.prev.r
            rdot = inp["rdot"] if inp["has_gnss"] else self.prev.rdot
            b = ins.Sample(f, w, r, rdot, self.sin_lat, self.cos_lat)
            self.ins = ins.propagate(ins.rate_3d, self.ins, self.prev, b, dt)
        self.prev = b

    # -- the epoch --------------------------------------------------------------------------
    def step(self, inp):
        """One epoch of the filter (the numpy reference of ``gis_filter_step``).

        Parameters
        ----------
        inp : dict
            The epoch's inputs: t (s), f (3, m/s²), w (3, rad/s), dw (3, rad/s²), has_dw,
            has_gnss, r (m), rdot (m/s), rddot (m/s²), lat (rad, geocentric), r_sigma (m).

        Returns
        -------
        status : int
            OK, or the refusal (the filter is then unchanged, ERR_NUMERIC excepted).
        out : dict or None
            The estimate of the epoch (``_output``), None when refused.
        """
        st = self._check(inp)
        if st != OK:
            return st, None
        self.correction = np.zeros(6)
        w = np.asarray(inp["w"], dtype=float)
        flags = FLAG_GNSS if inp["has_gnss"] else 0
        if not self.initialised:
            self._start(inp)
            flags |= FLAG_INIT
            dw = self.dw_est.copy()
        else:
            dt = inp["t"] - self.t_prev
            dw = self._rate_derivative(inp, w, dt)
            self._mechanise(inp, dw, dt)
            self._predict(w, dt)
        self.t_prev = inp["t"]
        innov, innov_sigma, nis = 0.0, 0.0, -1.0
        if inp["has_gnss"]:
            flags, innov, innov_sigma, nis = self._gnss_update(inp, w, dw, flags)
        if inp["t"] - self.t_start < self.cfg.align_s:
            self._align(inp)
        self._condition()
        if self.cfg.scheme == "dalembert-2d":
            qc, pc = self._qp(w)
            self.rddot_vert = self._balance_rddot(qc, pc, w, dw, inp["f"][2])
        mask = np.outer(self.act, self.act)
        if not (np.all(np.isfinite(self.x[self.act])) and np.all(np.isfinite(self.P[mask]))):
            self.initialised = False
            return ERR_NUMERIC, None
        return OK, self._output(inp, w, flags, innov, innov_sigma, nis)

    def _rate_derivative(self, inp, w, dt):
        """ω̇ of the epoch: the input's, or the low-passed difference of ω (docs/design.md §7)."""
        alpha = dt / (dt + DW_LOWPASS_TAU_S)
        if inp["has_dw"]:
            self.dw_est = np.array(inp["dw"], dtype=float)
        else:
            self.dw_est = self.dw_est + alpha * ((w - self.w_prev) / dt - self.dw_est)
        self.w_prev = w.copy()
        return self.dw_est.copy()

    def _predict(self, w, dt):
        """x ← Φ x, P ← Φ P Φᵀ + Q over dt at the mechanised state (docs/design.md §3)."""
        cfg = self.cfg
        q, p = self._qp(w)
        _, gamma = platform_field(q, self.sin_lat, self.cos_lat)
        self.speed = self._ground_speed(w, q[2])
        beta = self.speed / cfg.g3_corr_length if cfg.anomaly_model == "gauss_markov" else 0.0
        slope = self.speed if cfg.anomaly_model == "second_order" else 0.0
        a = model.system_matrix(cfg.scheme, w, gamma, beta, cfg.radius_gm_tau, slope)
        phi = model.transition(a, self.act, dt)
        qd = model.process_noise(cfg.scheme, w, gamma, q, p, self.speed, cfg, self.act, dt)
        mask = np.outer(self.act, self.act)
        self.x = np.where(self.act, phi @ np.where(self.act, self.x, 0.0), self.x)
        pa = np.where(mask, self.P, 0.0)
        self.P = np.where(mask, phi @ pa @ phi.T + 0.5 * (qd + qd.T), 0.0)
        self.last_phi, self.last_q = phi, qd   # for benchmarks (tools/bench.py)

    def _measurement(self, inp, q, p, w, dw, g, gamma):
        """The scheme's measurement (docs/design.md §3, §3a): row h, residual z and noise
        variance R, the D'Alembert residual or the GNSS radius."""
        cfg = self.cfg
        if cfg.scheme == "dalembert-2d":
            z = model.dalembert_residual(q, p, w, dw, inp["rddot"], inp["f"][2], g[2])
            h = model.dalembert_h(w, dw, gamma)
        else:
            rq = math.sqrt(q @ q)
            h = np.zeros(model.NX)
            h[0:3] = q / rq
            h[model.EG] = -1.0 if self.act[model.EG] else 0.0
            z = rq - inp["r"]
        rv = model.measurement_variance(cfg.scheme, w, gamma, cfg)
        if cfg.scheme == "radius-3d" and inp.get("r_sigma", 0.0) > 0:
            rv = inp["r_sigma"] ** 2
        return h, z, rv

    def _gnss_update(self, inp, w, dw, flags):
        """The gated scalar update of a GNSS epoch and the closed-loop correction; returns
        the flags and the innovation, its σ and the NIS."""
        cfg = self.cfg
        q, p = self._qp(w)
        g, gamma = platform_field(q, self.sin_lat, self.cos_lat)
        force = cfg.gate_max_rejects > 0 and self.rejects >= cfg.gate_max_rejects
        h, z, rv = self._measurement(inp, q, p, w, dw, g, gamma)
        self.last_h, self.last_z, self.last_r = h, z, rv
        innov, s, nis, outcome = self._update(h, z, rv, force)
        innov_sigma = math.sqrt(s) if s > 0 else 0.0
        if outcome == "accepted":
            flags |= FLAG_UPDATED | (FLAG_FORCED if force else 0)
            self.rejects = 0
            self._correct()
        elif outcome == "gated":
            flags |= FLAG_GATED
            self.rejects += 1
        else:
            flags |= FLAG_REFUSED
        return flags, innov, innov_sigma, nis

    def _align(self, inp):
        cfg = self.cfg
        w = inp["w"]
        r = self.r_vert if cfg.scheme == "dalembert-2d" else self.ins[2]
        for axis in range(2):
            state = model.DP1 + axis
            ideal = w[1] * r if axis == 0 else -w[0] * r
            w_other = w[1] if axis == 0 else w[0]
            computed = self.ins[2 + axis] if cfg.scheme == "dalembert-2d" else self.ins[3 + axis]
            var = cfg.gyro_sigma**2 * r * r + w_other**2 * cfg.radius_sigma**2
            h = np.zeros(model.NX)
            h[state] = 1.0
            if self._update(h, computed - ideal, var, False)[3] == "accepted":
                self._correct()

    def _condition(self):
        self.P = 0.5 * (self.P + self.P.T)
        for i in np.flatnonzero(self.act):
            if self.P[i, i] < self.cfg.var_floor[i]:
                self.P[i, i] = self.cfg.var_floor[i]
            if self.P[i, i] > self.cfg.var_cap[i]:
                c = math.sqrt(self.cfg.var_cap[i] / self.P[i, i])
                self.P[i, :] *= c
                self.P[:, i] *= c

    def _output(self, inp, w, flags, innov, innov_sigma, nis):
        q, p = self._qp(w)
        x, P, act = self.x, self.P, self.act
        sig = np.where(act, np.sqrt(np.abs(np.diag(P))), 0.0)
        qo = q - x[0:3]
        po = p - x[3:6]
        return dict(t=inp["t"], g3=x[model.G3], g3_sigma=sig[model.G3], f3=x[model.F3],
                    p1=po[0], p2=po[1], correction=self.correction.copy(),
                    f3_sigma=math.sqrt(P[model.F3, model.F3]), g1=x[model.G1], g2=x[model.G2],
                    q1=qo[0], q2=qo[1], q1_sigma=sig[0], q2_sigma=sig[1], q3_sigma=sig[2],
                    p1_sigma=sig[3], p2_sigma=sig[4], p3_sigma=sig[5],
                    tilt1=qo[0] / qo[2], tilt2=qo[1] / qo[2], innovation=innov,
                    innovation_sigma=innov_sigma, nis=nis, flags=flags,
                    x=x.copy(), p_diag=np.diag(P).copy())
