"""The strapdown front end of the flight library (firmware/src/gis_strapdown.c, docs/design.md
§11) in numpy: body-frame increments to the filter's platform input through an analytic
level platform. Written from the design, operation for operation where the order matters
for rounding, so that the C code can be held to it epoch by epoch (tests/fixtures).

Quaternions are (w, x, y, z), Hamilton, body → platform; body axes frd, platform E N U."""
import numpy as np

from . import field

SERIES_MAX_ANGLE = 0.1   # rad: below, the rotation vector's quaternion from its series
PENDING_MAX_RAD = 1e-4   # rad: the pending rotation is folded into the quaternion above it
HEADING_GIVEN, HEADING_GYROCOMPASS = 0, 1
AID_MIN_DV = 1.0         # m/s: a window integrating less horizontal acceleration is not used
AID_GATE = 5.0           # a window's heading error beyond 5 σ of the expected is refused (a fault)
AID_MAX_WINDOW_S = 600.0  # s: a window left open longer (a GNSS outage) is dropped
AID_JERK_TAU_S = 0.25    # s, each of the two lags the horizontal jerk is estimated through


def _quat_mul(a, b):
    return np.array([a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3],
                     a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2],
                     a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1],
                     a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0]])


def _quat_from_rotvec(v):
    a2 = float(v @ v)
    if a2 < SERIES_MAX_ANGLE ** 2:
        c = 1.0 - a2 / 8.0 + a2 * a2 / 384.0
        s = 0.5 - a2 / 48.0 + a2 * a2 / 3840.0
    else:
        a = np.sqrt(a2)
        c = np.cos(0.5 * a)
        s = np.sin(0.5 * a) / a
    return np.array([c, s * v[0], s * v[1], s * v[2]])


def _quat_rotate(q, v):
    """C(q) v."""
    u = q[1:]
    t = 2.0 * np.cross(u, v)
    return v + q[0] * t + np.cross(u, t)


def _normalise(q):
    return q / np.sqrt(q @ q)


def _quat_from_dcm(c):
    """Shepperd's method, from the largest of w, x, y, z."""
    tr = c[0, 0] + c[1, 1] + c[2, 2]
    if tr >= c[0, 0] and tr >= c[1, 1] and tr >= c[2, 2]:
        s = 2.0 * np.sqrt(1.0 + tr)
        q = [0.25 * s, (c[2, 1] - c[1, 2]) / s, (c[0, 2] - c[2, 0]) / s, (c[1, 0] - c[0, 1]) / s]
    elif c[0, 0] >= c[1, 1] and c[0, 0] >= c[2, 2]:
        s = 2.0 * np.sqrt(1.0 + c[0, 0] - c[1, 1] - c[2, 2])
        q = [(c[2, 1] - c[1, 2]) / s, 0.25 * s, (c[0, 1] + c[1, 0]) / s, (c[0, 2] + c[2, 0]) / s]
    elif c[1, 1] >= c[2, 2]:
        s = 2.0 * np.sqrt(1.0 + c[1, 1] - c[0, 0] - c[2, 2])
        q = [(c[0, 2] - c[2, 0]) / s, (c[0, 1] + c[1, 0]) / s, 0.25 * s, (c[1, 2] + c[2, 1]) / s]
    else:
        s = 2.0 * np.sqrt(1.0 + c[2, 2] - c[0, 0] - c[1, 1])
        q = [(c[1, 0] - c[0, 1]) / s, (c[0, 2] + c[2, 0]) / s, (c[1, 2] + c[2, 1]) / s, 0.25 * s]
    return _normalise(np.array(q))


def _triad_quat(a, b):
    """The rotation whose matrix has the columns a/|a|, a×b/|a×b| and their cross product."""
    n1 = np.sqrt(a @ a)
    t2 = np.cross(a, b)
    n2 = np.sqrt(t2 @ t2)
    if not (n1 > 0.0) or not (n2 > 1e-6 * n1 * np.sqrt(b @ b)):
        raise ValueError("TRIAD: parallel vectors")
    t1 = a / n1
    t2 = t2 / n2
    return _quat_from_dcm(np.column_stack([t1, t2, np.cross(t1, t2)]))


def _platform_rate(nav, tau):
    """ω of the level frame (design §11): the Earth and transport rate, and the levelling
    torque k q with k = 1/τ once the filter's tilt is fed back."""
    k = 1.0 / tau if nav["has_tilt"] and tau > 0.0 else 0.0
    p, q, r = nav["p"], nav["q"], nav["r"]
    return np.array([-(p[1] + k * q[1]) / r, (p[0] + k * q[0]) / r,
                     p[0] / r * np.sin(nav["lat"]) / np.cos(nav["lat"])])


def _mean_over_turn(w, T, v):
    w2 = w @ w
    if not (w2 > 0.0):
        return v
    x2 = 0.25 * w2 * T * T
    shrink = 1.0 - x2 / 6.0 + x2 * x2 / 120.0
    along = (w @ v) / w2
    return along * w + shrink * (v - along * w)


def _heading_vector(f_b, x_b, f_p, heading):
    nfb, nfp = np.sqrt(f_b @ f_b), np.sqrt(f_p @ f_p)
    sh, ch = np.sin(heading), np.cos(heading)
    if not (nfb > 0.0 and nfp > 0.0):
        raise ValueError("no specific force")
    c = (x_b @ f_b) / (nfb * np.sqrt(x_b @ x_b))
    a = (f_p[0] * sh + f_p[1] * ch) / nfp
    b = f_p[2] / nfp
    disc = a * a + b * b - c * c
    if not (disc > 0.01) or not (b > 0.5):
        raise ValueError("the body x axis is too close to the force")
    alpha = (c * a + b * np.sqrt(disc)) / (a * a + b * b)
    return np.array([alpha * sh, alpha * ch, (c - alpha * a) / b])


def _small_rotate(p, v):
    a = np.cross(p, v)
    return v + a + 0.5 * np.cross(p, a)


def _attitude_of(q, pending):
    return _normalise(_quat_mul(q, _quat_from_rotvec(pending)))


class FrontEnd:
    """The analytic platform, one IMU sample at a time (gis_strapdown_step).

    Parameters
    ----------
    align_s : float
        s, the alignment window.
    heading : int
        HEADING_GIVEN or HEADING_GYROCOMPASS.
    level_tau_s : float
        s, the levelling torque's time constant (0: none).
    aid_window_s : float
        s, the heading aid's window (0: no aid; design §11c).
    aid_vel_sigma : float
        m/s, 1σ of each GNSS horizontal velocity component at a window's ends.
    aid_heading_sigma : float
        rad, 1σ of the heading error after the alignment.
    aid_fit_s2 : float
        s², the GNSS velocity's bias per unit of horizontal jerk (0: instantaneous).
    """

    def __init__(self, align_s=60.0, heading=HEADING_GIVEN, level_tau_s=300.0,
                 aid_window_s=10.0, aid_vel_sigma=0.05, aid_heading_sigma=np.radians(3.0),
                 aid_fit_s2=0.0):
        self.align_s, self.heading, self.tau = align_s, heading, level_tau_s
        self.aid_window_s, self.aid_vel_sigma = aid_window_s, aid_vel_sigma
        self.aid_var = aid_heading_sigma ** 2
        self.aid_fit_s2 = aid_fit_s2
        self.aid_open = False
        self.aid_lp = None  # the horizontal force through one and two lags (eq. H3)
        self.aid_applied = 0.0
        self.aid_r = self.aid_lat = self.aid_rdot = 0.0
        self.quat = np.array([1.0, 0.0, 0.0, 0.0])
        self.pending = np.zeros(3)
        self.quat_out = self.quat.copy()
        self.dth_prev = np.zeros(3)
        self.dv_prev = np.zeros(3)
        self.f_prev = np.zeros(3)
        self.w_prev = np.zeros(3)
        self.dt_prev = 0.0
        self.t_prev = 0.0
        self.sum_dv = np.zeros(3)
        self.sum_dth = np.zeros(3)
        self.p_start = np.zeros(3)
        self.align_t = 0.0
        self.started = self.aligned = self.have_f = False

    def set_attitude(self, q):
        """Start aligned at the attitude q (w x y z, normalised here), as
        gis_strapdown_set_attitude.

        Parameters
        ----------
        q : array_like, shape (4,)
        """
        self.quat = _normalise(np.asarray(q, dtype=float))
        self.pending = np.zeros(3)
        self.quat_out = self.quat.copy()
        self.aligned, self.have_f = True, False

    def _advance(self, q, pend, phi):
        pend = pend + phi + 0.5 * np.cross(pend, phi)
        if pend @ pend > PENDING_MAX_RAD ** 2:
            return _attitude_of(q, pend), np.zeros(3)
        return q, pend

    def _finish_alignment(self, att, T, nav, w_now):
        q_inv = np.array([att[0], -att[1], -att[2], -att[3]])
        v = 0.5 * (self.p_start + nav["p"])
        g, _ = field.platform_field([0.0, 0.0, nav["r"]], np.sin(nav["lat"]), np.cos(nav["lat"]))
        f_p = np.cross(w_now, v) + (nav["p"] - self.p_start) / T - g
        f_p = _mean_over_turn(w_now, T, f_p)
        f_p = _quat_rotate(_quat_from_rotvec(-0.5 * T * w_now), f_p)
        f_b = _quat_rotate(q_inv, self._sum_dv / T)
        if self.heading == HEADING_GYROCOMPASS:
            sec_b = _quat_rotate(q_inv, self._sum_dth / T)
            sec_p = w_now
        else:
            sec_b = np.array([1.0, 0.0, 0.0])
            sec_p = _heading_vector(f_b, sec_b, f_p, nav["heading"])
        q_tb = _triad_quat(f_b, sec_b)
        q_tp = _triad_quat(f_p, sec_p)
        return _normalise(_quat_mul(q_tp, np.array([q_tb[0], -q_tb[1], -q_tb[2], -q_tb[3]])))

    def step(self, t, dtheta, dv, nav):
        """One sample over (t_prev, t], as gis_strapdown_step.

        Parameters
        ----------
        t : float
            s, the end of the interval.
        dtheta, dv : array_like, shape (3,)
            rad and m/s, the increments in body axes frd.
        nav : dict
            p (m/s, 3), q (m, 2), r (m), lat (rad, geocentric), heading (rad), has_tilt.

        Returns
        -------
        dict or None
            The platform input of the previous epoch: t (s), f (m/s², E N U), w (rad/s);
            None while aligning and at the first aligned sample.
        """
        dtheta = np.asarray(dtheta, dtype=float)
        dv = np.asarray(dv, dtype=float)
        w_now = _platform_rate(nav, self.tau)
        if not self.started:
            self.started = True
            self.t_prev = t
            self.dth_prev, self.dv_prev = dtheta.copy(), dv.copy()
            self.p_start = np.asarray(nav["p"], dtype=float).copy()
            self.w_prev = w_now
            return None
        dt = t - self.t_prev
        phi = dtheta + np.cross(self.dth_prev, dtheta) / 12.0
        dvb = dv + 0.5 * np.cross(dtheta, dv)
        dvb = dvb + (np.cross(self.dth_prev, dv) + np.cross(self.dv_prev, dtheta)) / 12.0
        q, pend = self.quat.copy(), self.pending.copy()
        t1 = _quat_rotate(q, _small_rotate(pend, dvb))
        out = None
        if not self.aligned:
            self._sum_dv = self.sum_dv + t1
            self._sum_dth = self.sum_dth + _quat_rotate(q, _small_rotate(pend, phi))
            q, pend = self._advance(q, pend, phi)
            if self.align_t + dt >= self.align_s:
                q = self._finish_alignment(_attitude_of(q, pend), self.align_t + dt, nav, w_now)
                self.quat_out = q.copy()
                pend = np.zeros(3)
                self.aligned, self.have_f = True, False
            self.sum_dv, self.sum_dth = self._sum_dv, self._sum_dth
            self.align_t += dt
        else:
            zeta = 0.5 * (self.w_prev + w_now) * dt
            f_now = (t1 - 0.5 * np.cross(zeta, t1)) / dt
            zb = -_quat_rotate(np.array([q[0], -q[1], -q[2], -q[3]]), zeta)
            zeta_b = zb - np.cross(pend, zb)
            phi = phi + zeta_b + 0.5 * np.cross(zeta_b, phi)
            if self.have_f:
                wsum = dt + self.dt_prev
                out = {"t": self.t_prev, "f": (dt * self.f_prev + self.dt_prev * f_now) / wsum,
                       "w": self.w_prev.copy()}
            self.quat_out = _attitude_of(self.quat, self.pending)
            q, pend = self._advance(q, pend, phi)
            self.f_prev = f_now
            self.have_f = True
        self.quat, self.pending = q, pend
        self.dth_prev, self.dv_prev = dtheta.copy(), dv.copy()
        self.w_prev = w_now
        self.dt_prev = dt
        self.t_prev = t
        return out

    def _aid_accel(self, f, w, v_h):
        """ṗ = F + G − ω × p, horizontal (design §11c, eq. H1)."""
        _g_up, g_north = field.normal_up_north(self.aid_r, self.aid_lat)
        return np.array([f[0] - (w[1] * self.aid_rdot - w[2] * v_h[1]),
                         f[1] + g_north - (w[2] * v_h[0] - w[0] * self.aid_rdot)])

    def _aid_close(self, vh):
        """A closed window's heading error (eq. H2), weighted and applied; rad."""
        a = self.aid_dv
        a2 = a @ a
        if not (a2 >= AID_MIN_DV ** 2):
            return 0.0
        d = np.asarray(vh) - self.aid_v0 - a
        r_eps = 2.0 * self.aid_vel_sigma ** 2 / a2
        eps = (a[0] * d[1] - a[1] * d[0]) / a2
        if not (eps * eps <= AID_GATE * AID_GATE * (self.aid_var + r_eps)):
            return 0.0
        gain = self.aid_var / (self.aid_var + r_eps)
        eps = gain * eps
        self.aid_var *= 1.0 - gain
        qz = np.array([np.cos(0.5 * eps), 0.0, 0.0, np.sin(0.5 * eps)])
        self.quat = _quat_mul(qz, self.quat)
        self.quat_out = _quat_mul(qz, self.quat_out)
        turn = np.array([[np.cos(eps), -np.sin(eps)], [np.sin(eps), np.cos(eps)]])
        self.f_prev = np.concatenate([turn @ self.f_prev[:2], self.f_prev[2:]])
        self.aid_lp = [turn @ self.aid_lp[0], turn @ self.aid_lp[1]]
        self.aid_applied += eps
        return eps

    def heading_aid(self, inp):
        """The in-flight heading aid, as gis_strapdown_heading_aid (design §11c).

        Parameters
        ----------
        inp : dict
            The filter's input of the epoch just given out: t (s), f (m/s², E N U),
            w (rad/s), has_gnss, has_vh, and with them vh (m/s, inertial E N), r (m),
            lat (rad), rdot (m/s).

        Returns
        -------
        float
            rad, the heading correction applied at this call.
        """
        if not self.aligned or self.aid_window_s == 0.0:
            return 0.0
        f = np.asarray(inp["f"], dtype=float)
        if self.aid_lp is None:
            dt = 0.0
            self.aid_lp = [f[:2].copy(), f[:2].copy()]
        else:
            dt = inp["t"] - self.aid_t_prev
            alpha = dt / (AID_JERK_TAU_S + dt)
            lp1 = self.aid_lp[0] + alpha * (f[:2] - self.aid_lp[0])
            self.aid_lp = [lp1, self.aid_lp[1] + alpha * (lp1 - self.aid_lp[1])]
        self.aid_t_prev = inp["t"]
        if self.aid_open:
            a = self._aid_accel(f, inp["w"], self.aid_v0 + self.aid_dv)
            self.aid_dv = self.aid_dv + 0.5 * (self.aid_a_prev + a) * dt
            self.aid_a_prev = a
            self.aid_t = inp["t"] - self.aid_t0
            if self.aid_t > AID_MAX_WINDOW_S:
                self.aid_open = False
        if not (inp["has_gnss"] and inp["has_vh"]):
            return 0.0
        self.aid_r, self.aid_lat, self.aid_rdot = inp["r"], inp["lat"], inp["rdot"]
        jerk = (self.aid_lp[0] - self.aid_lp[1]) / AID_JERK_TAU_S
        v_gnss = np.asarray(inp["vh"], dtype=float) - self.aid_fit_s2 * jerk
        eps = 0.0
        if self.aid_open and self.aid_t >= self.aid_window_s * (1.0 - 1e-6):
            eps = self._aid_close(v_gnss)
            self.aid_open = False
        if not self.aid_open:
            c, s = np.cos(eps), np.sin(eps)
            self.aid_v0 = v_gnss
            self.aid_a_prev = self._aid_accel([c * f[0] - s * f[1], s * f[0] + c * f[1]], inp["w"],
                                              self.aid_v0)
            self.aid_dv = np.zeros(2)
            self.aid_t = 0.0
            self.aid_t0 = inp["t"]
            self.aid_open = True
        return eps
