#!/usr/bin/env python3
"""make bench: speed, footprint and accuracy against the peers.

Writes build/bench/results.md and build/bench/results.csv; every figure carries the
command that produced it. Timings are ratios measured in this one run; nothing here is a
test threshold."""
import os
import re
import subprocess
import sys
import time

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "tools"))
BUILD = os.environ.get("BUILD", "build")
OUT = os.path.join(BUILD, "bench")
GIS = os.path.join(BUILD, "gis")
rows = []   # (section, item, value, unit, command)
md = []


def sh(cmd, **kw):
    r = subprocess.run(cmd, shell=True, capture_output=True, text=True, **kw)
    if r.returncode != 0:
        raise RuntimeError(f"{cmd}\n{r.stderr}")
    return r.stdout + r.stderr


def filter_bytes():
    """sizeof(gis_filter) in double precision, from the shared build of the flight library."""
    from gisref import cbind
    return int(cbind.load(os.path.join(BUILD, "libgis_py.so")).gisb_filter_size())


def record(section, item, value, unit, cmd):
    rows.append((section, item, value, unit, cmd))


def timed(cmd):
    """(wall s, max RSS kB) of a command, from /usr/bin/time."""
    out = sh(f"/usr/bin/time -f 'BENCH %e %M' {cmd}")
    m = re.findall(r"BENCH ([0-9.]+) ([0-9]+)", out)[-1]
    return float(m[0]), int(m[1])


def per_epoch_cost(stream):
    from filterpy.kalman import KalmanFilter
    from gisref.csvio import read_csv
    from gisref import __main__ as rm
    from gisref import filter as gf
    md.append("## 1. Per-epoch cost on the host\n")
    cmd = f"{BUILD}/bench_epoch {stream} 9"
    out = sh(cmd)
    c_ns = float(re.search(r"median_ns=([0-9.]+)", out).group(1))
    c_min = float(re.search(r"min_ns=([0-9.]+)", out).group(1))
    c_max = float(re.search(r"max_ns=([0-9.]+)", out).group(1))
    record("cost", "C flight filter, ns/epoch (median of 9)", c_ns, "ns", cmd)
    st = read_csv(stream)
    inputs = list(rm.inputs(st))[:3000]
    # numpy reference: the whole epoch (mechanisation + predict + update)
    times = []
    mats = []
    for rep in range(3):
        f = gf.Filter(gf.Config())
        t0 = time.perf_counter()
        for inp in inputs:
            f.step(inp)
            if rep == 0 and hasattr(f, "last_phi") and hasattr(f, "last_h"):
                mats.append((f.last_phi, f.last_q, f.last_h, f.last_r, f.last_z))
        times.append((time.perf_counter() - t0) / len(inputs) * 1e9)
    np_ns = float(np.median(times))
    record("cost", "numpy reference (gisref), ns/epoch (median of 3)", np_ns, "ns", "tools/bench.py: gisref.Filter.step")
    # filterpy with the same matrices: predict + update only (no mechanisation)
    from gisref import model
    nx = model.NX
    kf = KalmanFilter(dim_x=nx, dim_z=1)
    kf.P = np.eye(nx) * 1e-6
    fp_times = []
    for rep in range(3):
        t0 = time.perf_counter()
        for phi, q, h, r, z in mats:
            kf.F = phi
            kf.Q = q
            kf.H = h.reshape(1, nx)
            kf.R = np.array([[r]])
            kf.predict()
            kf.update(np.array([z]))
        fp_times.append((time.perf_counter() - t0) / len(mats) * 1e9)
    fp_ns = float(np.median(fp_times))
    record("cost", "filterpy KalmanFilter predict+update, ns/epoch (median of 3)", fp_ns, "ns",
           "tools/bench.py: filterpy.kalman.KalmanFilter(dim_x=NX, dim_z=1) with gisref's F, Q, H, R")
    md.append(f"Command: `{cmd}` (the stream: the paper's flight, 36 000 epochs, read into memory first); "
              f"the Python figures from `tools/bench.py` on its first 3 000 epochs.\n")
    md.append("| implementation | ns per epoch (median) | spread | ratio to C |\n|---|---|---|---|")
    md.append(f"| C flight filter (mechanisation + predict + update) | {c_ns:.0f} | {c_min:.0f}–{c_max:.0f} | 1 |")
    md.append(f"| numpy reference, same epoch | {np_ns:.0f} | {min(times):.0f}–{max(times):.0f} | {np_ns / c_ns:.0f} |")
    md.append(f"| filterpy KalmanFilter, predict + update only | {fp_ns:.0f} | {min(fp_times):.0f}–{max(fp_times):.0f} | {fp_ns / c_ns:.0f} |")
    verdict = "met" if fp_ns / c_ns >= 100 else "MISSED"
    md.append(f"\nTarget ≥ 100× faster than filterpy in the same run: **{verdict}** ({fp_ns / c_ns:.0f}×; filterpy does less work: no mechanisation).\n")
    return c_ns


def callgrind(stream, n_epochs):
    md.append("## 2. Instructions per epoch (valgrind callgrind)\n")
    cg = os.path.join(OUT, "cg.epoch")
    cmd = f"valgrind --tool=callgrind --callgrind-out-file={cg} {BUILD}/bench_epoch {stream} 1 --callgrind"
    sh(cmd)
    ann = sh(f"callgrind_annotate --inclusive=yes {cg}")

    def incl(fn):
        m = re.search(r"^\s*([0-9,]+) \([^)]*\)\s+\S*:?" + re.escape(fn) + r"\b", ann, re.M)
        if not m:
            m = re.search(r"^\s*([0-9,]+) .*\b" + re.escape(fn) + r"\b", ann, re.M)
        return int(m.group(1).replace(",", "")) / n_epochs if m else float("nan")
    step = incl("gis_filter_step")
    model = incl("gis_predict2d_model")
    pred = incl("gis_predict2d_apply")
    ins = incl("gis_ins2d_propagate")
    upd = incl("gis_kf_update_scalar")
    cg2 = os.path.join(OUT, "cg.run")
    cmd2 = f"valgrind --tool=callgrind --callgrind-out-file={cg2} {GIS} run {stream} -o {OUT}/cg-est.csv"
    sh(cmd2)
    ann2 = sh(f"callgrind_annotate {cg2}")
    m = re.search(r"([0-9,]+) \([^)]*\)\s+PROGRAM TOTALS", ann2)
    total = int(m.group(1).replace(",", "")) / n_epochs if m else float("nan")
    rows = [("gis_filter_step (the per-epoch call)", "gis_filter_step", step),
            ("  of which mechanisation (gis_ins2d_propagate)", "gis_ins2d_propagate", ins),
            ("  transition Φ and process noise Q (gis_predict2d_model)", "gis_predict2d_model", model),
            ("  covariance prediction Φ P Φᵀ + Q (gis_predict2d_apply)", "gis_predict2d_apply", pred),
            ("  scalar update (gis_kf_update_scalar)", "gis_kf_update_scalar", upd),
            ("gis run as a whole (parse, filter, format)", "gis run as a whole", total)]
    for _, key, v in rows:
        record("instructions", key, v, "instructions/epoch", cmd if key != "gis run as a whole" else cmd2)
    md.append(f"Commands: `{cmd}`; `{cmd2}`.\n")
    md.append("| part | instructions per epoch |\n|---|---|")
    for label, _, v in rows:
        md.append(f"| {label} | {v:,.0f} |")
    md.append("\nThe 2D scheme's prediction is in block form (firmware/src/gis_predict2d.h): "
              "Φ and Q are block-diagonal over (δq1 δq2 δp1 δp2) and (g3 f3), Φ_K is written out from "
              "the structure of A, and P' = Φ P Φᵀ + Q is three small fixed-size products.")
    v1 = "met" if step <= 3000 else "MISSED"
    v2 = "met" if total <= 20000 else "MISSED"
    md.append(f"\nTarget ≤ 3 000 instructions for the per-epoch call: **{v1}** ({step:,.0f}). "
              f"Target ≤ 20 000 for gis run end to end: **{v2}** ({total:,.0f}).\n")

def lag_cost(stream, n_epochs):
    """Instructions per epoch the fixed-lag smoother adds (gis_lag_step against
    gis_filter_step, callgrind, one pass each over the paper's stream) in both schemes,
    at 120 s with a snapshot every 10 s and at 60 s every 5 s."""
    md.append("## 2c. The fixed-lag smoother per epoch (valgrind callgrind, x86-64)\n")
    cg = os.path.join(OUT, "cg.lag")

    def per_epoch(*args):
        sh(f"valgrind --tool=callgrind --callgrind-out-file={cg} {BUILD}/bench_epoch {stream} 1 "
           f"--callgrind {' '.join(args)}")
        ann = sh(f"callgrind_annotate --inclusive=yes {cg}")
        fn = "gis_lag_step" if "--lag" in args else "gis_filter_step"
        m = re.search(r"^\s*([0-9,]+) \([^)]*\)\s+\S*:?" + fn + r"\b", ann, re.M)
        return int(m.group(1).replace(",", "")) / n_epochs if m else float("nan")
    md.append("| scheme | lag, spacing | gis_filter_step | gis_lag_step | added |\n|---|---|---|---|---|")
    worst = 0.0
    for scheme, flag in (("dalembert-2d", ()), ("radius-3d", ("--radius",))):
        base = per_epoch(*flag)
        for lag, spacing in ((120, 10), (60, 5)):
            with_lag = per_epoch(*flag, "--lag", str(lag), str(spacing))
            added = with_lag - base
            worst = max(worst, added)
            record("lag", f"{scheme} lag {lag} s every {spacing} s", added, "instructions/epoch added",
                   f"bench_epoch STREAM 1 --callgrind {' '.join(flag)} --lag {lag} {spacing}")
            md.append(f"| {scheme} | {lag} s, {spacing} s | {base:,.0f} | {with_lag:,.0f} | {added:,.0f} |")
    verdict = "met" if worst <= 2000 else "MISSED"
    md.append(f"\nTarget ≤ 2 000 instructions per epoch added, in both schemes on the paper's stream: "
              f"**{verdict}** (at most {worst:,.0f}).\n")


def strapdown_cost():
    """Instructions per aligned sample of gis_strapdown_step and of the heading aid
    (gis_strapdown_heading_aid, on each epoch given out): two callgrind counts of the same
    synthetic 100 Hz flight, N1 and N2 samples, differenced so that the 60 s alignment and
    the set-up cancel."""
    md.append("## 2b. The strapdown front end per IMU sample (valgrind callgrind, x86-64)\n")
    names = ("gis_strapdown_step", "gis_strapdown_heading_aid")
    counts = {}
    for n in (56000, 106000):
        cg = os.path.join(OUT, f"cg.strapdown.{n}")
        sh(f"valgrind --tool=callgrind --callgrind-out-file={cg} {BUILD}/bench_strapdown {n} --callgrind")
        ann = sh(f"callgrind_annotate --inclusive=yes {cg}")
        for name in names:
            m = re.search(rf"^\s*([0-9,]+) \([^)]*\)\s+\S*:?{name}\b", ann, re.M)
            counts[(n, name)] = int(m.group(1).replace(",", "")) if m else float("nan")
    per = {name: (counts[(106000, name)] - counts[(56000, name)]) / 50000.0 for name in names}
    total = sum(per.values())
    ns = sh(f"{BUILD}/bench_strapdown 106000").split()[0]
    cmd = f"valgrind --tool=callgrind {BUILD}/bench_strapdown N --callgrind, N = 56 000 and 106 000"
    for name in names:
        record("instructions", f"{name} per aligned sample", per[name], "instructions/sample", cmd)
    record("timing", "the strapdown front end per aligned sample", float(ns), "ns",
           f"{BUILD}/bench_strapdown 106000")
    verdict = "met" if total <= 1500 else "MISSED"
    md.append(f"Command: `{cmd}` (the difference of the two counts over 50 000 samples: the alignment "
              f"cancels). {per[names[0]]:,.0f} instructions per sample in gis_strapdown_step and "
              f"{per[names[1]]:,.0f} in the heading aid, {total:,.0f} together, {float(ns):.0f} ns on "
              f"this machine; it includes the sine and cosine of the latitude in the transport rate and "
              f"the aid's field (libm). Target ≤ 1 500: **{verdict}**. Its stack on the Cortex-M builds "
              f"is in section 3.\n")


def footprint(stream, truth):
    md.append("## 3. Footprint on Cortex-M7 (double and single precision) and Cortex-M4F (single)\n")
    res = {}
    # built apart from make's build/arm so that the test build is never overwritten
    for name, cpu, flags, d in (("Cortex-M7 double (fpv5-d16)", "-mcpu=cortex-m7 -mfpu=fpv5-d16", "", "arm-double"),
                                ("Cortex-M7 single (fpv5-sp-d16)", "-mcpu=cortex-m7 -mfpu=fpv5-sp-d16",
                                 "-DGIS_SINGLE_PRECISION", "arm-single"),
                                ("Cortex-M4F single (fpv4-sp-d16)", "-mcpu=cortex-m4 -mfpu=fpv4-sp-d16",
                                 "-DGIS_SINGLE_PRECISION", "m4f-single")):
        fw = os.path.join(OUT, d, "fw")
        os.makedirs(fw, exist_ok=True)
        objs = []
        # the sources only: the library's private headers live beside them
        for src in sorted(f for f in os.listdir("firmware/src") if f.endswith(".c")):
            o = os.path.join(fw, src[:-2] + ".o")
            sh(f"arm-none-eabi-gcc -std=c99 -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Werror "
               f"-Ifirmware/include {cpu} -mfloat-abi=hard -mthumb -O2 -ffunction-sections "
               f"-fdata-sections -Wframe-larger-than=512 -fstack-usage -fcallgraph-info=su {flags} "
               f"-c firmware/src/{src} -o {o}")
            objs.append(o)
        lib = os.path.join(OUT, d, "libgis.a")
        sh(f"rm -f {lib} && arm-none-eabi-ar rcs {lib} {' '.join(objs)}")
        size = sh(f"arm-none-eabi-size -t {lib}").strip().splitlines()[-1].split()
        stack = sh(f"python3 tools/stack_usage.py {fw} gis_filter_step")
        worst = int(re.search(r"worst stack of gis_filter_step: ([0-9]+)", stack).group(1))
        sd_stack = sh(f"python3 tools/stack_usage.py {fw} gis_strapdown_step")
        sd_worst = int(re.search(r"worst stack of gis_strapdown_step: ([0-9]+)", sd_stack).group(1))
        res[name] = (int(size[0]), int(size[1]), int(size[2]), worst, sd_worst)
        record("footprint", f"{name} text/data/bss/stack", "/".join(map(str, res[name])), "bytes",
               f"arm-none-eabi-size -t {lib}; tools/stack_usage.py")
    # accuracy of the single-precision library on the paper flight (host build, same code)
    sh(f"gcc -std=c99 -O2 -DGIS_SINGLE_PRECISION -Ifirmware/include -I{BUILD}/gen "
       f"$(sed -n 's/^SUNDIALS_CFLAGS := //p' {BUILD}/sundials.mk) host/*/*.c firmware/src/*.c -Ihost/cli -Ihost/io -Ihost/sim -Ihost/post "
       f"$(sed -n 's/^SUNDIALS_LIBS := //p' {BUILD}/sundials.mk) -lm -o {BUILD}/gis-float")
    from gistools import score
    acc = {}
    for name, exe in (("double", GIS), ("single", f"{BUILD}/gis-float")):
        est = os.path.join(OUT, f"est-{name}.csv")
        sh(f"{exe} run {stream} -o {est}")
        s = score.score(est, truth, stream, t_tol=0.01)  # float t: 2.4e-4 s resolution at 1 h
        acc[name] = s["causal_rms_mgal"]
        record("footprint", f"causal g3 RMS, {name} precision", acc[name], "mGal", f"{exe} run {stream}")
    md.append("| build | text | data | bss | worst stack of gis_filter_step | of gis_strapdown_step | causal g3 RMS, paper flight |\n|---|---|---|---|---|---|---|")
    for (name, v), a in zip(res.items(), (acc["double"], acc["single"], acc["single"])):
        md.append(f"| {name} | {v[0]} | {v[1]} | {v[2]} | {v[3]} B | {v[4]} B | {a:.2f} mGal |")
    md.append("\nThe accuracy column is the library's in that precision on the host (the same code); "
              "the Unity suite runs on both emulated cores (make test).")
    md.append(f"\nThe filter object is caller-owned ({filter_bytes()} bytes in double precision, sizeof(gis_filter)). "
              + ("Single precision is **not good enough**: " if acc["single"] > 1.5 * acc["double"] else "Single precision holds: ")
              + f"{acc['single']:.2f} mGal against {acc['double']:.2f} (float carries ~7 digits: r = 6.4e6 m "
              "is resolved to 0.5 m, the ~10 m/s² terms of eq. 2 to ~1e-6 m/s², 0.1 mGal, per term; time "
              "is whole seconds plus a float fraction (gis_time), so dt keeps 6e-8 s at any t).\n")


def accuracy():
    md.append("## 4. Accuracy against the peers\n")
    for cfg in ("host/configs/flight.ini", None):
        cmd = f"{sys.executable} -m gistools.study --post --out {OUT}/study" + (f" --config {cfg}" if cfg else "")
        out = sh(cmd)
        md.append(f"`{cmd}`\n")
        md.append(out)
        record("accuracy", f"table, config {cfg or 'the default a posteriori profile'}", "see results.md", "mGal", cmd)
    cmd = f"{sys.executable} -m gistools.study --set realistic --out {OUT}/study"
    out = sh(cmd)
    md.append(f"\nRealistic GNSS (`gis run imu.csv --gnss gnss.pos --smooth`):\n\n`{cmd}`\n")
    md.append(out)
    record("accuracy", "realistic GNSS table", "see results.md", "mGal", cmd)


def scale():
    md.append("## 5. Scale: time and peak memory against line length\n")
    md.append("Lines simulated by `gis sim` (100 Hz IMU, 10 Hz GNSS, the paper's errors).\n")
    md.append("The tuned column is `gis run --smooth --config host/configs/postprocess.ini`: 19 forward "
              "passes of the likelihood search over a replay file, then the smoothed run.\n")
    md.append("The --gnss column is `gis run imu.csv --gnss gnss.pos` on the same line: the IMU log and "
              "the RTKLIB solution that gis sim writes beside the stream (10 Hz fixes).\n")
    md.append("| epochs | gis run s (MB) | µs/epoch | gis run --smooth s (MB) | µs/epoch | gis post (rts) s (MB) | µs/epoch "
              "| --smooth tuned s (MB) | µs/epoch | gis run --gnss s (MB) | µs/epoch |\n|---|---|---|---|---|---|---|---|---|---|---|")
    per = []
    for n in (10_000, 100_000, 1_000_000, 3_600_000):
        d = os.path.join(OUT, f"scale-{n}")
        scn = os.path.join(OUT, f"scale-{n}.ini")
        with open(scn, "w") as fh:
            fh.write(f"[scenario]\nduration = {n / 100.0}\nimu_rate = 100\ngnss_rate = 10\n")
        sh(f"{GIS} sim {scn} -o {d}")
        s = os.path.join(d, "stream.csv")
        r1 = timed(f"{GIS} run {s} -o {d}/est.csv")
        r2 = timed(f"{GIS} run {s} -o {d}/sm.csv --smooth")
        r3 = timed(f"{GIS} post {d}/sm.csv -o {d}/final.csv")
        r4 = timed(f"{GIS} run {s} -o {d}/tuned.csv --smooth --config host/configs/postprocess.ini")
        os.remove(f"{d}/tuned.csv")
        r5 = timed(f"{GIS} run {d}/imu.csv --gnss {d}/gnss.pos -o {d}/gnss-est.csv")
        os.remove(f"{d}/gnss-est.csv")
        per.append((n, r1[0] / n * 1e6, r2[0] / n * 1e6, r3[0] / n * 1e6, r4[0] / n * 1e6, r5[0] / n * 1e6))
        md.append(f"| {n:,} | {r1[0]:.2f} ({r1[1] / 1024:.0f}) | {r1[0] / n * 1e6:.2f} | {r2[0]:.2f} ({r2[1] / 1024:.0f}) | "
                  f"{r2[0] / n * 1e6:.2f} | {r3[0]:.2f} ({r3[1] / 1024:.0f}) | {r3[0] / n * 1e6:.2f} | "
                  f"{r4[0]:.2f} ({r4[1] / 1024:.0f}) | {r4[0] / n * 1e6:.2f} | "
                  f"{r5[0]:.2f} ({r5[1] / 1024:.0f}) | {r5[0] / n * 1e6:.2f} |")
        for k, r in (("run", r1), ("run --smooth", r2), ("post", r3), ("run --smooth tuned", r4), ("run --gnss", r5)):
            record("scale", f"gis {k}, {n} epochs", r[0], "s", f"/usr/bin/time {GIS} {k} ...")
            record("scale", f"gis {k}, {n} epochs, max RSS", r[1], "kB", f"/usr/bin/time {GIS} {k} ...")
        if n == 3_600_000:
            verdict = "met" if r1[0] < 10 else "MISSED"
            md.append(f"\nTarget `gis run` on 3.6 M epochs < 10 s: **{verdict}** ({r1[0]:.1f} s). ")
            verdict = "met" if r5[0] <= 1.5 * r1[0] else "MISSED"
            md.append(f"Target `gis run --gnss` (10 h, 100 Hz IMU, 10 Hz GNSS) within 1.5x `gis run` on a stream "
                      f"of the same length: **{verdict}** ({r5[0] / r1[0]:.2f}x). ")
    lin = per[-1][1] / per[1][1]
    md.append(f"Cost per epoch at 3.6 M over 100 k: run {per[-1][1] / per[1][1]:.2f}, smooth {per[-1][2] / per[1][2]:.2f}, "
              f"post {per[-1][3] / per[1][3]:.2f}, tuned {per[-1][4] / per[1][4]:.2f} (1 = linear). gis run holds constant "
              "memory; --smooth holds 170 bytes per epoch on disk (the replay of the inputs, the smoothed values, one filter checkpoint per 4 096 epochs), tuning reads the same replay; "
              "post holds the line in memory.\n")


def _disk_held(pid, output=None):
    """Bytes in the regular files a process holds open for writing or reading, deleted or
    not: the replay, the checkpoints and the output temporaries of gis run (the inputs are
    counted apart by the caller); and of them, the output's temporary (output + '.tmp.*')."""
    total = out = 0
    output = os.path.abspath(output) if output else None  # /proc gives absolute paths
    try:
        for fd in os.listdir(f"/proc/{pid}/fd"):
            try:
                st = os.stat(f"/proc/{pid}/fd/{fd}")
                target = os.readlink(f"/proc/{pid}/fd/{fd}")
            except OSError:
                continue
            if (st.st_mode & 0o170000) == 0o100000:
                total += st.st_size
                if output and target.startswith(output + ".tmp."):
                    out += st.st_size
    except OSError:
        pass
    return total, out


def run_with_peak_disk(args, exclude_bytes, output=None):
    """Wall time, exit status, peak bytes held on disk by a command (sampled every 0.2 s
    from /proc/PID/fd: its open regular files, less exclude_bytes, the inputs it reads),
    the peak of the same less the output's own temporary, and stderr."""
    t0 = time.monotonic()
    proc = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    peak = peak_tmp = 0
    while proc.poll() is None:
        total, out = _disk_held(proc.pid, output)
        peak = max(peak, total - exclude_bytes)
        peak_tmp = max(peak_tmp, total - out - exclude_bytes)
        time.sleep(0.2)
    err = proc.stderr.read()
    return time.monotonic() - t0, proc.returncode, max(peak, 0), max(peak_tmp, 0), err


def long_fast_line():
    """A 10-hour line at 400 Hz (the rate strapdown IMUs log), 10 Hz GNSS, smoothed with
    --gnss: the time, and the peak disk the run holds besides its inputs and its output."""
    md.append("## 6. A 10-hour 400 Hz line smoothed\n")
    d = os.path.join(OUT, "long-400hz")
    scn = os.path.join(OUT, "long-400hz.ini")
    with open(scn, "w") as fh:
        fh.write("[scenario]\nduration = 36000\nimu_rate = 400\ngnss_rate = 10\n[solution]\nrate = 10\n")
    sh(f"{GIS} sim {scn} -o {d}")
    imu, pos, est = os.path.join(d, "imu.csv"), os.path.join(d, "gnss.pos"), os.path.join(d, "est.csv")
    for name in ("stream.csv", "truth.csv"):
        os.remove(os.path.join(d, name))  # not needed here: keep the disk for the run
    inputs = os.path.getsize(imu) + os.path.getsize(pos)
    wall, rc, peak, peak_tmp, err = run_with_peak_disk(
        [GIS, "run", imu, "--gnss", pos, "--smooth", "--profile", "flight", "-o", est], inputs, est)
    if rc != 0:
        raise RuntimeError(f"gis run on the 10-hour 400 Hz line failed: {err}")
    n = sum(1 for ln in open(imu) if ln[:1].isdigit())
    out_size = os.path.getsize(est)
    md.append(f"`gis run imu.csv --gnss gnss.pos --smooth --profile flight` on {n:,} epochs "
              f"(IMU log {os.path.getsize(imu) / 1e9:.2f} GB): {wall:.0f} s ({wall / n * 1e6:.1f} µs/epoch), "
              f"peak disk held besides the inputs {peak / 1e9:.2f} GB, the output file "
              f"({out_size / 1e9:.2f} GB, written once, after the backward pass) included; "
              f"besides the inputs and the output {peak_tmp / 1e9:.2f} GB (the replay, the checkpoints and "
              f"the smoothed values), against the IMU log's {os.path.getsize(imu) / 1e9:.2f} GB. "
              f"Spill of the smoother: {[ln for ln in err.splitlines() if 'spilled' in ln][-1].split(', ', 1)[1]}\n")
    record("long", "gis run --gnss --smooth, 10 h at 400 Hz", wall, "s", "gis run imu.csv --gnss gnss.pos --smooth --profile flight")
    record("long", "peak disk held besides the inputs", peak / 1e9, "GB", "sampled from /proc/PID/fd every 0.2 s")
    record("long", "peak disk held besides the inputs and the output", peak_tmp / 1e9, "GB",
           "the same, less the output's temporary")
    for name in os.listdir(d):
        os.remove(os.path.join(d, name))


def main():
    os.makedirs(OUT, exist_ok=True)
    md.append("# Benchmarks (make bench)\n")
    md.append(f"Machine: {os.uname().machine}, {os.cpu_count()} cores; one run, figures are ratios within it.\n")
    stream, truth = os.path.join(OUT, "paper", "stream.csv"), os.path.join(OUT, "paper", "truth.csv")
    sh(f"{GIS} sim host/scenarios/paper.ini -o {os.path.join(OUT, 'paper')}")
    per_epoch_cost(stream)
    callgrind(stream, 36000)
    lag_cost(stream, 36000)
    strapdown_cost()
    footprint(stream, truth)
    accuracy()
    scale()
    long_fast_line()
    with open(os.path.join(OUT, "results.md"), "w") as fh:
        fh.write("\n".join(md) + "\n")
    with open(os.path.join(OUT, "results.csv"), "w") as fh:
        fh.write("# make bench results; value in unit; command behind each\nsection,item,value,unit,command\n")
        for r in rows:
            fh.write(",".join('"%s"' % str(x).replace('"', "'") for x in r) + "\n")
    print("\n".join(md))
    return 0


if __name__ == "__main__":
    sys.exit(main())
