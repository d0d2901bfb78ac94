"""A fixed-lag smoother of g3 on the reference filter (docs/design.md §6b): gravity on
board a fixed time behind the aircraft, with bounded memory.

Every ``spacing_s`` seconds the filter's g3 estimate is kept as a snapshot: its value z, its
variance v and its cross-covariance c = Cov(δx, z) with the filter's error state. A
snapshot is a state that never changes, so the prediction carries only c, as a state
vector is carried (c ← Φ c), and each scalar update with row h, innovation y, variance S
and u = P h moves it as an augmented state would:

.. math::

    a = c^T h, \\qquad z \\leftarrow z + \\frac{a}{S} y, \\qquad
    v \\leftarrow v - \\frac{a^2}{S}, \\qquad c \\leftarrow c - \\frac{a}{S} u .

So z and √v are at every moment the fixed-interval (Rauch–Tung–Striebel) smoothed g3 of
the snapshot's epoch from the data so far, without any backward pass. Its σ given the
filter's f3 (the vertical accelerometer's bias: the line's constant offset, which a
survey's ties remove) is

.. math::

    \\sigma_{tied} = \\sqrt{v - c_{f3}^2 / P_{f3 f3}},

from the same numbers (c_f3 the f3 entry of c), at the epoch it is read; a snapshot closed
by a restart keeps the value of its stretch's last epoch; a snapshot whose age
reaches the lag is given out and dropped, at most one per epoch (the flight library's
rule, ``gis/gis_lag.h``: its output is one value per epoch). A restart closes the
snapshots held: final, given out first, one per epoch. Memory: NX + 2 numbers per
snapshot, whatever the line's length; cost per epoch: one Φ c per snapshot and, per
update, one dot product and one axpy per snapshot (the flight library carries one common
map and two sums folded in once per spacing instead, docs/design.md §6b; this form is the
reference it is held to). The
closed-loop correction moves the mechanisation and zeroes δx's mean, not its covariance,
and g3 is not corrected: nothing to do there. A variance cap of the filter's
conditioning scales a row and column of P, and c with it."""
import math

import numpy as np

from . import model
from .filter import OK, Filter

# s: the slack of the time comparisons (a snapshot due at t − t_last ≥ spacing, given out at
# age ≥ lag), so that epochs on a nominal grid (0.1 s steps summed in floating point) fall
# on the same side in this code and in the C library's whole-plus-fraction time
TIME_SLACK_S = 1e-6


class LagFilter(Filter):
    """The reference filter with the fixed-lag smoother of g3.

    Parameters
    ----------
    cfg : Config
        The filter's configuration.
    lag_s : float
        s, the age at which a snapshot is given out.
    spacing_s : float
        s, the least time between two snapshots (the decimation): a snapshot is taken at the
        first epoch of a (re)start and then at the first epoch at least spacing_s after
        the last one.
    """

    def __init__(self, cfg=None, lag_s=120.0, spacing_s=10.0):
        super().__init__(cfg)
        self.lag_s = float(lag_s)
        self.spacing_s = float(spacing_s)
        self.closed = []  # (t, g3, σ, σ given f3) of a stretch before a restart: final, first out
        self._clear()

    def _clear(self):
        # the window, oldest first: epochs (s), values z (m/s²), variances v ((m/s²)²) and
        # the cross-covariances c as the columns of one matrix, so that Φ c of every
        # snapshot is one product
        self.snap_t = []
        self.snap_z = np.zeros(0)
        self.snap_v = np.zeros(0)
        self.snap_c = np.zeros((model.NX, 0))
        self.last_snap_t = None  # s, the epoch of the last snapshot taken since the (re)start

    def _start(self, inp):
        # a restart: the window's snapshots lose their link to the filter (closed, final:
        # they drain one per epoch before any other is given out), their σ given f3 that of
        # the stretch's last epoch
        closing = self.window()
        super()._start(inp)
        self.closed += closing
        self._clear()

    def _predict(self, w, dt):
        super()._predict(w, dt)
        if self.snap_z.size:
            act = self.act
            self.snap_c = np.where(act[:, None], self.last_phi @ np.where(act[:, None], self.snap_c, 0.0), 0.0)

    def _update(self, h, z, r, force):
        ha = np.where(self.act, h, 0.0)
        u = np.where(self.act, self.P @ ha, 0.0)
        res = super()._update(h, z, r, force)
        if res[3] == "accepted" and self.snap_z.size:
            y, s_var = res[0], res[1]
            a = ha @ self.snap_c
            self.snap_z = self.snap_z + a / s_var * y
            self.snap_v = self.snap_v - a * a / s_var
            self.snap_c = self.snap_c - np.outer(u, a / s_var)
        return res

    def _condition(self):
        before = np.diag(self.P).copy()
        super()._condition()
        capped = self.act & (before > self.cfg.var_cap)
        for i in np.flatnonzero(capped):
            self.snap_c[i, :] *= math.sqrt(self.cfg.var_cap[i] / before[i])

    def step(self, inp):
        """One epoch of the filter and of the smoother.

        Parameters
        ----------
        inp : dict
            As ``Filter.step``.

        Returns
        -------
        status : int
        out : dict or None
            ``Filter.step``'s, with ``lagged``: the snapshot given out at this epoch, a
            list of at most one (t, g3, σ, σ given f3) in s, m/s², m/s², m/s², and
            ``lag_closed``: True when it
            is one of a stretch before a restart (final, though younger than the lag).
        """
        st, out = super().step(inp)
        if st != OK:
            return st, out
        t = inp["t"]
        out["lag_closed"] = bool(self.closed)
        if self.closed:
            out["lagged"] = [self.closed.pop(0)]
        else:
            due = bool(self.snap_t) and t - self.snap_t[0] >= self.lag_s - TIME_SLACK_S
            out["lagged"] = self._take(1 if due else 0)
        if self.last_snap_t is None or t - self.last_snap_t >= self.spacing_s - TIME_SLACK_S:
            g = model.G3
            self.last_snap_t = t
            self.snap_t.append(t)
            self.snap_z = np.append(self.snap_z, self.x[g])
            self.snap_v = np.append(self.snap_v, self.P[g, g])
            self.snap_c = np.column_stack([self.snap_c, np.where(self.act, self.P[:, g], 0.0)])
        return st, out

    def _estimate(self, j):
        """Snapshot j as (t, g3, σ, σ given f3) in s, m/s², m/s², m/s²."""
        v = self.snap_v[j]
        f = model.F3
        vt = v - self.snap_c[f, j] ** 2 / self.P[f, f] if self.act[f] and self.P[f, f] > 0.0 else v
        return (self.snap_t[j], float(self.snap_z[j]), math.sqrt(max(v, 0.0)),
                math.sqrt(max(vt, 0.0)))

    def _take(self, n):
        given = [self._estimate(j) for j in range(n)]
        if n:
            self.snap_t = self.snap_t[n:]
            self.snap_z = self.snap_z[n:]
            self.snap_v = self.snap_v[n:]
            self.snap_c = self.snap_c[:, n:]
        return given

    def window(self):
        """The snapshots still in the window, oldest first.

        Returns
        -------
        list of tuple
            (t, g3, σ, σ given f3) in s, m/s², m/s², m/s²: the smoothed g3 of each from the
            data so far.
        """
        return [self._estimate(j) for j in range(len(self.snap_t))]
