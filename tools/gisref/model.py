"""The error model on the (q, p, g, f3) layout plus the GNSS radius error state
(docs/design.md §3, §3a): layout, system matrix, transition, process and measurement noise, the
D'Alembert residual and its H row."""
import numpy as np

# G3S, the along-track slope of g3 ((m/s²)/m), is a state of the second-order anomaly
# model only (as in build/gis, whose library carries it; the flight build has 11 states)
DQ1, DQ2, DQ3, DP1, DP2, DP3, G1, G2, G3, F3, EG, G3S = range(12)
NX = 12


def skew_minus(w):
    """The matrix of v ↦ −ω × v (docs/design.md §3: the −ω× terms of the error dynamics).

    Parameters
    ----------
    w : array_like, shape (3,)
        rad/s, the platform's absolute rate ω.

    Returns
    -------
    numpy.ndarray, shape (3, 3)
    """
    return np.array([[0.0, w[2], -w[1]], [-w[2], 0.0, w[0]], [w[1], -w[0], 0.0]])


def active_states(scheme, estimate_g12, radius_gm_sigma=0.0, second_order=False):
    """Which states of the layout a configuration estimates (docs/design.md §3, §3a).

    Parameters
    ----------
    scheme : {"dalembert-2d", "radius-3d"}
        The measurement scheme: the 2D scheme has no δq3, δp3 (the radius errors enter as
        noise) and no GNSS error state.
    estimate_g12 : bool
        Whether g1 and g2 are states.
    radius_gm_sigma : float
        m, the stationary σ of the correlated GNSS radius error (radius-3d; 0: no state).
    second_order : bool
        Whether the along-track slope of g3 is a state (second-order anomaly model).

    Returns
    -------
    numpy.ndarray of bool, shape (NX,)
    """
    act = np.ones(NX, dtype=bool)
    act[G3S] = second_order
    if scheme == "dalembert-2d":
        act[[DQ3, DP3]] = False
    if not estimate_g12:
        act[[G1, G2]] = False
    act[EG] = scheme == "radius-3d" and radius_gm_sigma > 0.0
    return act


def system_matrix(scheme, w, gamma, anomaly_decay, radius_gm_tau=300.0, slope_rate=0.0):
    """The continuous system matrix A of δẋ = A δx + noise (docs/design.md §3, linearised eq. 1).

    For dalembert-2d the horizontal block with δq3 = ε and δp3 = ε1 − ω2 δq1 + ω1 δq2:
    δq̇1 = ω3 δq2 + δp1, δq̇2 = −ω3 δq1 + δp2,
    δṗ1 = (ω2² + Γ11) δq1 + (Γ12 − ω1ω2) δq2 + ω3 δp2 − g1, and likewise δṗ2. For radius-3d
    δq̇ = −ω×δq + δp, δṗ = Γ δq − ω×δp − g + f3 e3, and ε̇_gm = −ε_gm/τ (§3a).

    Parameters
    ----------
    scheme : {"dalembert-2d", "radius-3d"}
    w : array_like, shape (3,)
        rad/s, the measured platform rate.
    gamma : array_like, shape (3, 3)
        1/s², the normal-field gradient Γ at the computed point.
    anomaly_decay : float
        1/s, β of a Gauss–Markov anomaly (ġ = −β g; 0 for a random walk).
    radius_gm_tau : float
        s, τ of the correlated GNSS radius error.
    slope_rate : float
        m/s, the ground speed v in the second-order model (ġ3 = v s); 0 otherwise.

    Returns
    -------
    numpy.ndarray, shape (NX, NX)
    """
    a = np.zeros((NX, NX))
    a[G3, G3S] = slope_rate
    if scheme == "dalembert-2d":
        # horizontal error dynamics with dq3 = eps, dp3 = eps1 - w2 dq1 + w1 dq2
        a[DQ1, [DQ2, DP1]] = [w[2], 1.0]
        a[DQ2, [DQ1, DP2]] = [-w[2], 1.0]
        a[DP1, [DQ1, DQ2, DP2, G1]] = [w[1] ** 2 + gamma[0, 0], gamma[0, 1] - w[0] * w[1], w[2], -1.0]
        a[DP2, [DQ1, DQ2, DP1, G2]] = [gamma[1, 0] - w[0] * w[1], w[0] ** 2 + gamma[1, 1], -w[2], -1.0]
    else:
        q, p, g = slice(0, 3), slice(3, 6), slice(6, 9)
        m = skew_minus(w)
        a[q, q] = m
        a[q, p] = np.eye(3)
        a[p, q] = gamma
        a[p, p] = m
        a[p, g] = -np.eye(3)
        a[DP3, F3] = 1.0
        a[EG, EG] = -1.0 / radius_gm_tau   # Gauss-Markov GNSS radius error (docs/design.md §3a)
    a[[G1, G2, G3], [G1, G2, G3]] = -anomaly_decay
    return a


def transition(a, active, dt):
    """The transition over one epoch, Φ = I + A dt + (A dt)²/2, on the active states
    (docs/design.md §3); inhibited rows and columns keep the identity.

    Parameters
    ----------
    a : numpy.ndarray, shape (NX, NX)
        The system matrix (``system_matrix``).
    active : numpy.ndarray of bool, shape (NX,)
    dt : float
        s, the epoch's interval.

    Returns
    -------
    numpy.ndarray, shape (NX, NX)
    """
    m = np.where(np.outer(active, active), a * dt, 0.0)
    return np.eye(NX) + m + 0.5 * (m @ m)


def cross_matrix(v):
    """The matrix [v×] of u ↦ v × u.

    Parameters
    ----------
    v : array_like, shape (3,)

    Returns
    -------
    numpy.ndarray, shape (3, 3)
    """
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def process_noise(scheme, w, gamma, q, p, speed, cfg, active, dt):
    """The discrete process noise over dt (docs/design.md §3): Q = Σ (σ dt)² b bᵀ over the white
    inputs, each with its input column b (gyros: [q×] and [p×]; horizontal accelerometers;
    radius-3d: the white f3; dalembert-2d: ε on r̃ through (−ω2, ω1, Γ13, Γ23) and ε1 on ṙ̃),
    plus the anomaly's, f3's and the GNSS error's own terms.

    Parameters
    ----------
    scheme : {"dalembert-2d", "radius-3d"}
    w, gamma : array_like
        rad/s and 1/s², the rate and the field gradient at the computed point.
    q, p : array_like, shape (3,)
        m and m/s, the computed position and specific momentum.
    speed : float
        m/s, the ground speed that converts the along-track models to time.
    cfg : gisref.filter.Config
    active : numpy.ndarray of bool, shape (NX,)
    dt : float
        s.

    Returns
    -------
    numpy.ndarray, shape (NX, NX)
        Products of the states' units.
    """
    b = np.zeros((NX, 8))
    sig = np.zeros(8)
    # gyro nu_k: dq' += -nu x q = [q x] nu, dp' += [p x] nu
    b[0:3, 0:3] = cross_matrix(q)
    b[3:6, 0:3] = cross_matrix(p)
    sig[0:3] = cfg.gyro_sigma
    b[DP1, 3] = b[DP2, 4] = 1.0
    sig[3:5] = cfg.accel_h_sigma
    if scheme == "radius-3d":
        b[DP3, 5] = 1.0
        sig[5] = cfg.accel_v_sigma
    else:
        b[[DQ1, DQ2, DP1, DP2], 5] = [-w[1], w[0], gamma[0, 2], gamma[1, 2]]   # radius eps
        sig[5] = cfg.radius_sigma
        b[[DP1, DP2], 6] = [-w[1], w[0]]                                       # r-dot eps1
        sig[6] = cfg.rdot_sigma
    b[~active, :] = 0.0
    qd = (b * (sig * dt) ** 2) @ b.T
    if cfg.anomaly_model == "gauss_markov":
        g3_rate = 2.0 * cfg.g3_sigma**2 * speed / cfg.g3_corr_length
    else:
        g3_rate = cfg.g3_psd_per_m * speed
    qd[G3, G3] += g3_rate * dt
    if active[G1]:
        qd[G1, G1] += cfg.g12_psd_per_m * speed * dt
        qd[G2, G2] += cfg.g12_psd_per_m * speed * dt
    qd[F3, F3] += cfg.f3_psd * dt
    if active[G3S]:
        # integrated random walk: the slope's white noise (PSD q per metre³ of track) seen
        # through g3' = v s over dt: q v [v² dt³/3, v dt²/2; v dt²/2, dt]
        qv = cfg.g3_slope_psd_per_m3 * speed
        qd[G3, G3] += qv * speed * speed * dt**3 / 3.0
        qd[G3, G3S] += qv * speed * dt**2 / 2.0
        qd[G3S, G3] += qv * speed * dt**2 / 2.0
        qd[G3S, G3S] += qv * dt
    if active[EG]:
        qd[EG, EG] += 2.0 * cfg.radius_gm_sigma**2 / cfg.radius_gm_tau * dt
    return qd


def measurement_variance(scheme, w, gamma, cfg):
    """The variance of the measurement noise from the sensor specification: for dalembert-2d
    v = ε2 + (ω1² + ω2² − Γ33) ε − f3_white (docs/design.md §3), for radius-3d v = −ε.

    Parameters
    ----------
    scheme : {"dalembert-2d", "radius-3d"}
    w, gamma : array_like
        rad/s and 1/s².
    cfg : gisref.filter.Config

    Returns
    -------
    float
        (m/s²)² for dalembert-2d, m² for radius-3d.
    """
    if scheme == "radius-3d":
        return cfg.radius_sigma**2
    c = w[0] ** 2 + w[1] ** 2 - gamma[2, 2]
    return cfg.rddot_sigma**2 + (c * cfg.radius_sigma) ** 2 + cfg.accel_v_sigma**2


def dalembert_residual(q, p, w, dw, rddot, f3, g3):
    """The D'Alembert residual of paper eq. 2 (docs/design.md §3):
    z = r̈ − (ω̇2 + ω1ω3) q1 − (ω2ω3 − ω̇1) q2 + (ω1² + ω2²) q3 − 2ω2 p1 + 2ω1 p2 − G3 − F3.

    Parameters
    ----------
    q, p : array_like
        m and m/s, the computed position (q3 = r̃) and momentum (p1, p2).
    w, dw : array_like, shape (3,)
        rad/s and rad/s², the rate and its derivative.
    rddot : float
        m/s², r̈ from GNSS.
    f3 : float
        m/s², the measured vertical specific force.
    g3 : float
        m/s², the normal field's G3 at the computed point.

    Returns
    -------
    float
        m/s².
    """
    return (rddot - (dw[1] + w[0] * w[2]) * q[0] - (w[1] * w[2] - dw[0]) * q[1]
            + (w[0] ** 2 + w[1] ** 2) * q[2] - 2.0 * w[1] * p[0] + 2.0 * w[0] * p[1] - g3 - f3)


def dalembert_h(w, dw, gamma):
    """The row H of the linearised D'Alembert measurement ẑ = H δx + v (docs/design.md §3, our
    signs): −(ω̇2 + ω1ω3 + Γ31) on δq1, −(ω2ω3 − ω̇1 + Γ32) on δq2, −2ω2 on δp1, 2ω1 on δp2,
    1 on g3, −1 on f3.

    Parameters
    ----------
    w, dw : array_like, shape (3,)
        rad/s and rad/s².
    gamma : array_like, shape (3, 3)
        1/s², the normal-field gradient.

    Returns
    -------
    numpy.ndarray, shape (NX,)
    """
    h = np.zeros(NX)
    h[DQ1] = -(dw[1] + w[0] * w[2] + gamma[2, 0])
    h[DQ2] = -(w[1] * w[2] - dw[0] + gamma[2, 1])
    h[DP1] = -2.0 * w[1]
    h[DP2] = 2.0 * w[0]
    h[G3] = 1.0
    h[F3] = -1.0
    return h
