"""The numpy reference (tools/gisref): analytic cases, covariance health, agreement with
the C library driven through ctypes, and filter consistency over a 50-seed Monte Carlo."""
import math
import os
from multiprocessing import Pool

import numpy as np
import pytest
from scipy.stats import chi2

from gistools import flight
from gisref import __main__ as runner
from gisref import cbind, model
from gisref import strapdown as sdr
from gisref import filter as gf
from gisref.field import normal_up_north, platform_field, potential


def stream_dict(fl):
    tr = flight.truth(fl)
    st = flight.stream(fl, tr)
    s = {"t": st["t"], "r": st["r"], "rdot": st["rdot"], "rddot": st["rddot"], "lat": st["lat"]}
    for i in range(3):
        s[f"f{i + 1}"] = st["f"][:, i]
        s[f"w{i + 1}"] = st["w"][:, i]
        s[f"dw{i + 1}"] = st["dw"][:, i]
    return s, tr


def test_field_is_the_gradient_of_the_potential_and_gamma_its_jacobian():
    for r, lat in ((6.38e6, 0.3), (6.5e6, -1.1), (6379137.0, math.radians(45))):
        up, north = normal_up_north(r, lat)
        h = 2.0
        assert abs((potential(r + h, math.sin(lat)) - potential(r - h, math.sin(lat))) / (2 * h) - up) < 5e-8
        hp = 2e-7
        dn = (potential(r, math.sin(lat + hp)) - potential(r, math.sin(lat - hp))) / (2 * hp * r)
        assert abs(dn - north) < 5e-8
    q = np.array([120.0, -340.0, 6.381e6])
    _, gam = platform_field(q, math.sin(0.9), math.cos(0.9))
    for j in range(3):
        e = np.zeros(3)
        e[j] = 1.0
        gp, _ = platform_field(q + e, math.sin(0.9), math.cos(0.9))
        gm, _ = platform_field(q - e, math.sin(0.9), math.cos(0.9))
        assert np.all(np.abs((gp - gm) / 2 - gam[:, j]) < 1e-13)


def test_residual_vanishes_on_exact_kinematics_and_h_is_its_linearisation():
    fl = flight.Flight(duration=600.0, heading_deg=35.0, lat_deg=52.0, noise=False)
    tr = flight.truth(fl)
    for k in range(0, tr["t"].size, 500):
        q, p, w, dw = tr["q"][k], tr["p"][k], tr["w"][k], tr["dw"][k]
        s, c = math.sin(tr["lat"][k]), math.cos(tr["lat"][k])
        g, gam = platform_field(q, s, c)
        g3_true = g[2] + tr["g"][k, 2]
        assert abs(model.dalembert_residual(q, p, w, dw, tr["rddot"][k], tr["f"][k, 2], g3_true)) < 1e-9
    # H against central differences at a point off the radius (cf. tests/unit/test_dalembert.c)
    q0 = np.array([40.0, -25.0, tr["r"][100]])
    p0 = tr["p"][100][:2] + [0.02, -0.01]
    w, dw = tr["w"][100], tr["dw"][100]
    s, c = math.sin(tr["lat"][100]), math.cos(tr["lat"][100])
    _, gam = platform_field(q0, s, c)
    h = model.dalembert_h(w, dw, gam)

    def z(q, p):
        return model.dalembert_residual(q, p, w, dw, 0.0, 0.0, platform_field(q, s, c)[0][2])

    for idx, d in ((model.DQ1, 10.0), (model.DQ2, 10.0)):
        e = np.zeros(3)
        e[idx] = d
        assert abs(0.5 * (z(q0 + e, p0) - z(q0 - e, p0)) - h[idx] * d) < 1e-4 * abs(h[idx] * d) + 2e-15
    for idx, j in ((model.DP1, 0), (model.DP2, 1)):
        e = np.zeros(2)
        e[j] = 0.01
        assert abs(0.5 * (z(q0, p0 + e) - z(q0, p0 - e)) - h[idx] * 0.01) < 1e-4 * abs(h[idx] * 0.01) + 2e-15


def test_converges_to_a_constant_anomaly_without_noise():
    fl = flight.Flight(duration=900.0, noise=False, masses=[])
    s, _ = stream_dict(fl)
    s["f3"] = s["f3"] - 2e-4  # a constant anomaly of 20 mGal: F3 = r'' - ... - (G3 + g3)
    rows = runner.run(s, gf.Config())
    assert abs(rows[-1]["g3"] - 2e-4) < 1e-7
    assert abs(rows[-1]["q1"]) < 0.05 and abs(rows[-1]["q2"]) < 0.05


@pytest.mark.parametrize("scheme", ["dalembert-2d", "radius-3d"])
def test_covariance_stays_symmetric_and_positive_definite(scheme):
    fl = flight.Flight(duration=600.0, gnss_rate=5.0, gaps=[(200.0, 260.0)], outliers=2, seed=5)
    s, _ = stream_dict(fl)
    f = gf.Filter(gf.Config(scheme=scheme))
    for k, inp in enumerate(runner.inputs(s)):
        st, _ = f.step(inp)
        assert st == gf.OK
        if k % 97 == 0:
            pa = f.P[np.ix_(f.act, f.act)]
            assert np.array_equal(f.P, f.P.T)
            np.linalg.cholesky(pa)  # raises if not positive definite


@pytest.mark.parametrize("scheme", ["dalembert-2d", "radius-3d"])
def test_c_library_through_ctypes_matches_the_reference_epoch_by_epoch(scheme):
    lib = cbind.load()
    fl = flight.Flight(duration=120.0, rate=10.0, gnss_rate=5.0, outliers=2, heading_deg=70.0, seed=9)
    s, _ = stream_dict(fl)
    ref = gf.Filter(gf.Config(scheme=scheme))
    cf = cbind.CFilter(scheme, lib=lib)
    tol = 1e-8 if scheme == "radius-3d" else 1e-9  # see tests/unit/test_fixtures.c
    for inp in runner.inputs(s):
        sr, out_r = ref.step(inp)
        sc, out_c, x, pd = cf.step(inp)
        assert sr == sc == gf.OK
        assert out_c.flags == out_r["flags"]
        sig = math.sqrt(out_r["p_diag"][model.G3])
        assert abs(out_c.g[2] - out_r["g3"]) <= tol * (abs(out_r["g3"]) + sig)
        assert abs(out_c.g_sigma[2] - out_r["g3_sigma"]) <= tol * out_r["g3_sigma"]
        # the flight build has no slope state (the reference's 12th, inhibited here)
        assert np.all(np.abs(np.array(pd) - out_r["p_diag"][:cbind.NX]) <= tol * np.abs(out_r["p_diag"][:cbind.NX]))
        assert np.all(out_r["p_diag"][cbind.NX:] == 0.0)


def _one_run(seed):
    fl = flight.Flight(duration=900.0, rate=5.0, gnss_rate=5.0, seed=1000 + seed)
    s, tr = stream_dict(fl)
    rows = runner.run(s, gf.Config())
    g = np.array([r["g3"] for r in rows])
    sg = np.array([r["g3_sigma"] for r in rows])
    nis = np.array([r["nis"] for r in rows])
    return (g - tr["g"][:, 2]) ** 2 / sg**2, nis


def test_monte_carlo_nees_of_g3_and_nis_are_consistent():
    """50 noise realisations of one flight through the reference. At each epoch the mean
    NIS over the runs (1 dof each) and the mean NEES of g3 must lie within the 95 %
    chi-square bounds for 50 runs, chi2(50)/50 in [0.647, 1.428]: the NIS at 90 % of the
    epochs (95 % expected; consecutive epochs are correlated), and the NEES on average over
    the line. The g3 NEES is not asserted epoch by epoch: a random-walk model cannot follow
    the deterministic lag at steep anomaly gradients (measured: ~55 % of epochs in bounds,
    docs/results.md)."""
    runs = 50
    with Pool(min(2, os.cpu_count() or 1)) as pool:
        res = pool.map(_one_run, range(runs))
    nees = np.array([r[0] for r in res])
    nis = np.array([r[1] for r in res])
    lo, hi = chi2.ppf([0.025, 0.975], runs) / runs
    sel = slice(600, None, 25)  # after the start-up transient (2 min), every 5 s
    anees = nees[:, sel].mean(0)
    anis = nis[:, sel].mean(0)
    frac_nis = np.mean((anis > lo) & (anis < hi))
    print(f"ANEES(g3) mean {anees.mean():.3f}, in bounds {np.mean((anees > lo) & (anees < hi)):.2f}; "
          f"ANIS mean {anis.mean():.3f}, in bounds {frac_nis:.2f}; bounds [{lo:.3f}, {hi:.3f}]")
    assert frac_nis >= 0.90
    assert lo < anis.mean() < hi
    assert lo < anees.mean() < hi


def test_the_reference_depends_on_nothing_of_the_tools():
    """gisref is the numpy reference the C is held to: it must not lean on gistools (the
    study, scoring and report code that itself uses gisref), or the two would test each
    other. Every import of every module of gisref, read from its source."""
    import ast
    import gisref
    pkg = os.path.dirname(gisref.__file__)
    found = []
    for name in sorted(os.listdir(pkg)):
        if not name.endswith(".py"):
            continue
        tree = ast.parse(open(os.path.join(pkg, name), encoding="utf-8").read())
        for node in ast.walk(tree):
            mods = [a.name for a in node.names] if isinstance(node, ast.Import) else \
                [node.module or ""] if isinstance(node, ast.ImportFrom) else []
            found += [f"{name}: {m}" for m in mods if m.split(".")[0] == "gistools"]
    assert not found, found


def _python_sources():
    import glob
    tools = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))), "tools")
    return sorted(glob.glob(os.path.join(tools, "gisref", "*.py")) +
                  glob.glob(os.path.join(tools, "gistools", "*.py")))


def test_no_function_of_the_python_packages_is_over_60_lines():
    """Long functions are split into their steps: at most 60 lines from the first
    statement after the docstring to the end of every function of gisref and gistools."""
    import ast
    long = []
    for path in _python_sources():
        tree = ast.parse(open(path, encoding="utf-8").read())
        for node in ast.walk(tree):
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
                body = node.body[1:] if ast.get_docstring(node) and len(node.body) > 1 else node.body
                n = node.end_lineno - body[0].lineno + 1
                if n > 60:
                    long.append(f"{os.path.basename(path)}:{node.lineno} {node.name}: {n} lines")
    assert not long, long


def test_every_import_inside_a_function_says_why():
    """Imports go at the top of a module; the exceptions (optional or heavy libraries that
    only one step needs) carry the reason in a comment on the line."""
    import ast
    bare = []
    for path in _python_sources():
        src = open(path, encoding="utf-8").read()
        lines = src.splitlines()
        for node in ast.walk(ast.parse(src)):
            if isinstance(node, (ast.Import, ast.ImportFrom)) and node.col_offset > 0:
                line = lines[node.lineno - 1]
                if "#" not in line:
                    bare.append(f"{os.path.basename(path)}:{node.lineno}: {line.strip()}")
    assert not bare, bare


def test_every_public_function_and_class_has_a_numpydoc_docstring():
    """Every public function, class and method of gisref and gistools says what it takes
    and gives: a docstring with a Parameters section when it takes arguments and a Returns
    (or Yields) section when it returns a value; a class describes its Attributes or its
    constructor's Parameters."""
    import ast
    bad = []
    for path in _python_sources():
        tree = ast.parse(open(path, encoding="utf-8").read())
        items = []
        for node in tree.body:
            if isinstance(node, (ast.FunctionDef, ast.ClassDef)) and not node.name.startswith("_"):
                items.append((node.name, node))
                if isinstance(node, ast.ClassDef):
                    items += [(f"{node.name}.{m.name}", m) for m in node.body
                              if isinstance(m, ast.FunctionDef) and not m.name.startswith("_")]
        for name, node in items:
            doc = ast.get_docstring(node) or ""
            where = f"{os.path.basename(path)}: {name}"
            if not doc:
                bad.append(where + ": no docstring")
                continue
            if isinstance(node, ast.ClassDef):
                fields = [n for n in node.body if isinstance(n, ast.AnnAssign)]
                init = [n for n in node.body if isinstance(n, ast.FunctionDef) and n.name == "__init__"]
                takes = bool(fields) or any(len(f.args.args) > 1 for f in init)
                if takes and "Attributes" not in doc and "Parameters" not in doc:
                    bad.append(where + ": no Attributes or Parameters")
                continue
            args = [a.arg for a in node.args.args if a.arg not in ("self", "cls")]
            returns = any(isinstance(n, ast.Return) and n.value is not None for n in ast.walk(node))
            yields = any(isinstance(n, (ast.Yield, ast.YieldFrom)) for n in ast.walk(node))
            if args and "Parameters" not in doc:
                bad.append(where + ": no Parameters")
            if returns and "Returns" not in doc:
                bad.append(where + ": no Returns")
            if yields and "Yields" not in doc:
                bad.append(where + ": no Yields")
    assert not bad, bad


def test_strapdown_reference_gives_a_spinning_bodys_constant_force():
    """gisref.strapdown against a closed form: a body spinning at 1 rad/s about its z axis
    under a constant specific force in a non-turning platform (zero momentum at the
    equator), started at a known attitude. Δv in body axes is the integral of the rotating
    force; the front end must give the force back to the (ρh)²/6 of its rotation and sculling
    terms on the rotating part, 3.7e-5 m/s² of the 2.24 m/s² horizontal force at ρh = 0.01:
    4e-5 allowed (without the ½ Δθ × Δv term the error would be ρh/2 · |F|, 0.5 %)."""
    h, rho = 0.01, 1.0
    fp = np.array([1.0, -2.0, 9.8])
    fe = sdr.FrontEnd()
    fe.set_attitude([1.0, 0.0, 0.0, 0.0])
    nav = {"p": np.zeros(3), "q": np.zeros(2), "r": 6.38e6, "lat": 0.0, "heading": 0.0,
           "has_tilt": False}
    worst, n = 0.0, 0
    for k in range(1001):
        t1, t0 = k * h, k * h - h
        ic = (np.sin(rho * t1) - np.sin(rho * t0)) / rho
        is_ = (np.cos(rho * t0) - np.cos(rho * t1)) / rho
        dv = [ic * fp[0] + is_ * fp[1], -is_ * fp[0] + ic * fp[1], fp[2] * h]
        out = fe.step(t1, [0.0, 0.0, rho * h], dv, nav)
        if out is not None and k > 2:
            worst = max(worst, float(np.max(np.abs(out["f"] - fp))))
            n += 1
    assert n > 990
    assert worst < 4e-5, worst
