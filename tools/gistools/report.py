"""Accuracy of every a posteriori method on one simulated line, the classic chain at its
best cut-off and the oracle Wiener bound (docs/design.md §6, §9), and the figures.

    python -m gistools.report DIR [--gis build/gis] [--figures]

DIR holds stream.csv and truth.csv (gis sim or gistools gen). Runs `gis run --smooth` and
`gis post` for every method, writes DIR/report.md, DIR/results.csv and with --figures
DIR/fig1.png (the Kalman estimate and its wavelet estimate, as the paper's Fig. 1),
fig2.png (true g and the final estimate, Fig. 2), fig3.png (errors), fig4.png (NIS).
The truth is used only to score, never by a method."""
import argparse
import os
import subprocess
import sys

import numpy as np
from scipy.signal import butter, filtfilt

from . import score
from gisref.csvio import read_csv

METHODS = ["phi", "universal", "sure", "bayes", "discrepancy", "butterworth", "rts"]
DEFAULT_METHOD = "rts"   # host/cli/cmd_post.c DEFAULT_METHOD; chosen by gistools.study --post
MGAL = score.MGAL


def classic_chain(st, tr, cutoffs=range(30, 910, 10)):
    """The classic scalar chain (docs/design.md §9): the direct observation (eq. 2 with the ideal
    platform) low-passed by a zero-phase 4th-order Butterworth, at every cut-off period of
    cutoffs (30–900 s: wide enough that the best is inside the range on every study line).

    Parameters
    ----------
    st, tr : dict
        The stream and the truth.
    cutoffs : iterable of float
        s.

    Returns
    -------
    best_rms : float
        m/s².
    best_cutoff : float
        s.
    estimate : numpy.ndarray
        m/s², on the GNSS grid.
    grid : numpy.ndarray
        Its epochs' indices.
    """
    idx, y = score.direct_observation(st)
    dt = float(np.median(np.diff(st["t"][idx])))
    grid = np.arange(idx[0], idx[-1] + 1, max(1, int(round(dt / np.median(np.diff(st["t"]))))))
    yu = np.interp(grid, idx, y)
    mask = score.span_mask(st["t"][grid])
    best = (np.inf, None, None)
    for c in cutoffs:
        b, a = butter(4, 2.0 * dt / c)
        est = filtfilt(b, a, yu, padlen=min(len(yu) - 1, int(3 * c / dt)))
        r = score.rms(est - tr["g3"][grid], mask)
        if r < best[0]:
            best = (r, c, est)
    return best[0], best[1], best[2], grid


# s: the lag of the fixed-lag smoother run beside the a posteriori path (gis run --lag), the
# on-board estimate an operator sees this long after the aircraft passed
LAG_S = 120.0


def evaluate(d, gis="build/gis", config=None):
    """The whole chain on a line: gis run --smooth, every gis post method, and the classic chain,
    each against the truth and the oracle bound.

    Parameters
    ----------
    d : str
        The line's directory (stream.csv, truth.csv).
    gis : str
    config : str, optional
        A filter configuration for gis run.

    Returns
    -------
    (dict, dict)
        RMS (m/s²) per estimate and the bound; the series for the figures.
    """
    def run(*args):
        r = subprocess.run([gis, *args], capture_output=True, text=True)
        if r.returncode != 0:
            raise RuntimeError(r.stderr)
    st_path, tr_path, est_path = (os.path.join(d, f) for f in ("stream.csv", "truth.csv", "est.csv"))
    run("run", st_path, "-o", est_path, "--smooth", "--lag", str(LAG_S),
        *(["--config", config] if config else []))
    st, tr, est = read_csv(st_path), read_csv(tr_path), read_csv(est_path)
    mask = score.span_mask(tr["t"])
    out = {"causal": score.rms(est["g3"] - tr["g3"], mask),
           # at the snapshots given out at the full lag (not the line's last window)
           "lag": score.rms(est["g3_lag"] - tr["g3"], mask & (est["g3_lag_age"] >= LAG_S - 1e-6))}
    finals = {}
    for m in METHODS:
        p = os.path.join(d, f"final-{m}.csv")
        run("post", est_path, "-o", p, "--method", m)
        finals[m] = read_csv(p)["g3"]
        out[m] = score.rms(finals[m] - tr["g3"], mask)
    have = np.isfinite(st["r"])
    step = max(1, int(round(np.median(np.diff(st["t"][have])) / np.median(np.diff(st["t"])))))
    out["wiener_bound"] = score.oracle_bound(st, tr, step)
    out["classic"], out["classic_cutoff_s"], classic_est, grid = classic_chain(st, tr)
    return out, dict(st=st, tr=tr, est=est, finals=finals, classic=(grid, classic_est))


def table(rows, labels):
    """A Markdown table of RMS (mGal) and its ratio to the bound, one column per line.

    Parameters
    ----------
    rows : list of dict
        From ``evaluate``.
    labels : list of str

    Returns
    -------
    str
    """
    keys = ["causal", "lag"] + METHODS + ["classic", "wiener_bound"]
    names = {"causal": "causal Kalman (gis run)",
             "lag": f"fixed-lag {LAG_S:.0f} s, on board (gis run --lag, one value per 10 s)",
             "rts": "rts (gis run --smooth)",
             "classic": "classic chain, best cut-off", "wiener_bound": "oracle Wiener bound"}
    lines = ["| method | " + " | ".join(labels) + " |", "|---|" + "---|" * len(labels)]
    for k in keys:
        cells = []
        for r in rows:
            v = r[k] / MGAL
            extra = f" @{r['classic_cutoff_s']} s" if k == "classic" else ""
            cells.append(f"{v:.2f}{extra} ({r[k] / r['wiener_bound']:.2f})")
        label = names.get(k, f"{k} (gis post)") + (" — default" if k == DEFAULT_METHOD else "")
        lines.append(f"| {label} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _lagged_figure(plt, tm, g, est, save):
    """fig5.png: the causal, lagged and final estimates of g3 with the truth (mGal over
    minutes), as an operator sees them at once, LAG_S later and after landing."""
    fig, ax = plt.subplots(figsize=(9, 4))
    lag = np.isfinite(est["g3_lag"])
    ax.plot(tm, g, lw=1.6, color="k", label="true g3")
    ax.plot(tm, est["g3"] / MGAL, lw=0.6, color="0.6", label="causal (on board, at once)")
    ax.plot(tm[lag], est["g3_lag"][lag] / MGAL, "o-", ms=2.5, lw=0.8,
            label=f"fixed-lag (on board, {LAG_S:.0f} s later)")
    ax.plot(tm, est["g3_rts"] / MGAL, lw=1.0, label="final (after landing: RTS)")
    ax.set(xlabel="time (min)", ylabel="g3 (mGal)", title="Causal, lagged and final estimates")
    ax.legend(fontsize=8)
    save(fig, "fig5.png")


def figures(d, data):
    """The report's figures of one line: g3 and its estimates, and their errors.

    Parameters
    ----------
    d : str
        Where the PNG files go.
    data : dict
        The series of ``evaluate``.
    """
    import matplotlib  # heavy (a backend, ~0.5 s): only the figures need it
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # after the backend is chosen
    t = data["tr"]["t"]
    g = data["tr"]["g3"] / MGAL
    est = data["est"]
    fin = data["finals"]
    tm = t / 60.0

    def save(fig, name):
        fig.tight_layout()
        fig.savefig(os.path.join(d, name), dpi=110)
        plt.close(fig)

    fig, ax = plt.subplots(figsize=(9, 4))
    ax.plot(tm, est["g3"] / MGAL, lw=0.6, color="0.6", label="Kalman estimate g3 (causal)")
    ax.plot(tm, fin["phi"] / MGAL, lw=1.2, label="its wavelet estimate (db10, criterion Φ)")
    ax.set(xlabel="time (min)", ylabel="g3 (mGal)", title="Fig. 1 analog: Kalman estimate and its wavelet estimate")
    ax.legend()
    save(fig, "fig1.png")

    fig, ax = plt.subplots(figsize=(9, 4))
    ax.plot(tm, g, lw=1.6, color="k", label="true g3")
    ax.plot(tm, fin[DEFAULT_METHOD] / MGAL, lw=1.0, label=f"final estimate ({DEFAULT_METHOD})")
    ax.set(xlabel="time (min)", ylabel="g3 (mGal)", title="Fig. 2 analog: true anomaly and the final estimate")
    ax.legend()
    save(fig, "fig2.png")

    fig, ax = plt.subplots(figsize=(9, 4))
    ax.plot(tm, (est["g3"] / MGAL) - g, lw=0.6, label="causal − true")
    ax.plot(tm, (est["g3_rts"] / MGAL) - g, lw=0.9, label="RTS − true")
    ax.fill_between(tm, -est["g3_rts_sigma"] / MGAL, est["g3_rts_sigma"] / MGAL, color="C1", alpha=0.15, label="RTS ±1σ")
    gx, ce = data["classic"]
    ax.plot(t[gx] / 60.0, ce / MGAL - g[gx], lw=0.9, label="classic chain − true")
    ax.set(xlabel="time (min)", ylabel="error (mGal)", title="Errors against the truth", ylim=(-15, 15))
    ax.legend(ncol=2, fontsize=8)
    save(fig, "fig3.png")

    _lagged_figure(plt, tm, g, est, save)

    fig, ax = plt.subplots(figsize=(9, 3.5))
    nis = est["nis"]
    ok = nis >= 0
    k = 100
    run_mean = np.convolve(np.where(ok, nis, 0.0), np.ones(k) / k, "same")
    ax.semilogy(tm[ok], nis[ok], ",", color="0.6", label="NIS per epoch")
    ax.semilogy(tm, run_mean, lw=1.0, label=f"running mean ({k} epochs)")
    ax.axhline(1.0, color="k", lw=0.8)
    ax.axhline(25.0, color="r", lw=0.8, ls="--", label="gate (5σ)")
    ax.set(xlabel="time (min)", ylabel="NIS (1)", title="Normalised innovation squared", ylim=(1e-6, 1e4))
    ax.legend(fontsize=8)
    save(fig, "fig4.png")


def main(argv=None):
    """``gistools report DIR``: every study line evaluated (``evaluate``), the Markdown report on
    stdout and with --figures its PNG files in DIR.

    Parameters
    ----------
    argv : list of str, optional
        ``DIR [--gis PATH] [--figures] [--config INI]``.

    Returns
    -------
    int
        0 (a failed gis run raises).
    """
    ap = argparse.ArgumentParser(prog="gistools.report")
    ap.add_argument("dir")
    ap.add_argument("--gis", default="build/gis")
    ap.add_argument("--figures", action="store_true")
    ap.add_argument("--config", default=None, help="filter configuration for gis run --smooth")
    a = ap.parse_args(argv)
    res, data = evaluate(a.dir, a.gis, a.config)
    if a.figures:
        figures(a.dir, data)
    md = ["# Accuracy of the a posteriori processing", "",
          f"Line: `{a.dir}` ({data['tr']['t'].size} epochs), filter configuration: "
          f"`{a.config or 'defaults'}`. RMS error of g3 over the 5–95 % span, mGal, "
          "and (in brackets) as a ratio to the oracle Wiener bound. Commands: `gis run --smooth`, "
          "`gis post --method NAME`, classic chain and bound from `tools/gistools` (the truth is used "
          "only to score and, for the peer, to pick its best cut-off).", "",
          table([res], ["this line"]), ""]
    with open(os.path.join(a.dir, "est.csv")) as fh:
        tuned = [l[2:].strip() for l in fh if l.startswith("# tuned:")]
    if tuned:
        md += [f"The smoother's model parameter was chosen by the innovation likelihood: {tuned[0]}.", ""]
    if a.figures:
        md += ["![Fig. 1](fig1.png)", "", "![Fig. 2](fig2.png)", "", "![errors](fig3.png)", "",
               "![causal, lagged and final](fig5.png)", "", "![NIS](fig4.png)", ""]
    with open(os.path.join(a.dir, "report.md"), "w") as fh:
        fh.write("\n".join(md))
    with open(os.path.join(a.dir, "results.csv"), "w") as fh:
        fh.write("# RMS of g3 over the 5-95 % span, m/s^2\nmethod,rms\n")
        for k, v in res.items():
            fh.write(f"{k},{v!r}\n")
    print("\n".join(md[4:5]))
    return 0


if __name__ == "__main__":
    sys.exit(main())
