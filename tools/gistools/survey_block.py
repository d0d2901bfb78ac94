"""gistools survey-block DIR [--lines 12] [--ties 4] [--seed S] [--strapdown GRADE]: write a
survey block's scenarios for gis sim, its manifest and the truth it is scored against.

The block (host/scenarios/survey/block_a is this program's output with the defaults):
- lines: parallel north–south lines, alternately flown north and south, 2 km apart, each
  40 km of line plus a run-in and a run-out; ties: east–west lines across them;
- one anomaly field for the whole block: point masses fixed to the Earth (mass_geo) at
  1.5–12 km below the flight level, so features of 2–20 km;
- each line its own vertical accelerometer bias (0.1–2 mGal, either sign) and drift
  (up to 0.5 mGal/h), and a realistic GNSS solution (3 cm white + 3 cm Gauss–Markov over
  300 s on the height, 1 cm on north and east, 10 Hz, fixes off the IMU grid);
- with --strapdown navigation|tactical, each line is also flown with a strapdown IMU of
  that grade at 100 Hz (gis sim's [strapdown] section: 2° of trim pitch, light turbulence,
  a mounting misalignment, a lever arm to the antenna), and the manifest names its
  body-frame log (imu_body.csv), which gis run takes through the strapdown front end; the
  per-line accelerometer bias is then the grade's turn-on bias, drawn by gis sim from the
  line's seed, in place of the [imu] bias and drift of the platform block;
- survey.toml: the manifest of gistools survey, with tie values at the first point of
  every second tie line (a base value of the field there);
- truth.csv beside it: the masses, for the truth grid (gistools survey --truth).

Truth values: the masses' attraction by harmonica (spherical point masses, the simulator's
own field: tests/py/test_sim.py holds the two to 1 µGal) plus the difference between the
flight library's normal field and WGS84 normal gravity (dg_ref of gis run, from the host
library's geodesy)."""
import argparse
import ctypes
import math
import os
import sys

import numpy as np
import pymap3d

A_WGS84 = 6378137.0
B_WGS84 = 6356752.314245
KM = 1000.0


def ellipsoid_radius(lat_gc_deg):
    """The geocentric radius of the WGS84 ellipsoid.

    Parameters
    ----------
    lat_gc_deg : float
        deg, geocentric latitude.

    Returns
    -------
    float
        m.
    """
    c, s = math.cos(math.radians(lat_gc_deg)), math.sin(math.radians(lat_gc_deg))
    return A_WGS84 * B_WGS84 / math.sqrt((B_WGS84 * c) ** 2 + (A_WGS84 * s) ** 2)


class Block:
    """The survey block's geometry in a local frame, x east and y north (m) about (lat0, lon0),
    geocentric degrees: parallel lines and perpendicular ties.

    Parameters
    ----------
    lat0, lon0 : float
        deg.
    n_lines : int
    spacing, length, run_in : float
        m.
    n_ties : int
    height : float
        m above the ellipsoid.
    speed : float
        m/s.
    """

    def __init__(self, lat0=52.0, lon0=5.0, n_lines=12, spacing=2 * KM, length=40 * KM,
                 n_ties=4, height=1000.0, speed=70.0, run_in=8 * KM):
        self.lat0, self.lon0 = lat0, lon0
        self.n_lines, self.spacing, self.length, self.n_ties = n_lines, spacing, length, n_ties
        self.height, self.speed, self.run_in = height, speed, run_in
        self.r0 = ellipsoid_radius(lat0) + height

    def to_latlon(self, x, y):
        """Geocentric latitude and longitude (deg) of a point of the block's frame (x east, y north,
        m), on the sphere of radius r0.

        Parameters
        ----------
        x, y : float

        Returns
        -------
        (float, float)
        """
        lat = self.lat0 + math.degrees(y / self.r0)
        lon = self.lon0 + math.degrees(x / (self.r0 * math.cos(math.radians(lat))))
        return lat, lon

    def lines(self):
        """The block's flight lines, run-in included.

        Returns
        -------
        list of (str, float, float, float, float)
            Name, start x0 and y0 (m), heading (deg) and length (m) of each line.
        """
        width = (self.n_lines - 1) * self.spacing
        out = []
        for i in range(self.n_lines):
            x = -0.5 * width + i * self.spacing
            north = i % 2 == 0
            y0 = -0.5 * self.length - self.run_in if north else 0.5 * self.length + self.run_in
            out.append((f"L{i + 1:02d}", x, y0, 0.0 if north else 180.0, self.length + 2 * self.run_in))
        tie_span = width + 2 * self.run_in + 4 * KM
        for j in range(self.n_ties):
            y = -0.5 * self.length + (j + 0.5) * self.length / self.n_ties
            east = j % 2 == 0
            x0 = -0.5 * tie_span if east else 0.5 * tie_span
            out.append((f"T{j + 1}", x0, y, 90.0 if east else 270.0, tie_span))
        return out

    def masses(self, rng, n=24):
        """The block's truth: n masses over it, 1.5–12 km below the flight level, GM of either sign
        (tens of mGal at most).

        Parameters
        ----------
        rng : numpy.random.Generator
        n : int

        Returns
        -------
        list of (float, float, float, float)
            Latitude and longitude (deg), depth below a (m) and GM (m³/s²).
        """
        out = []
        hw = 0.5 * ((self.n_lines - 1) * self.spacing) + 4 * KM
        hl = 0.5 * self.length + 4 * KM
        for _ in range(n):
            x, y = rng.uniform(-hw, hw), rng.uniform(-hl, hl)
            below = rng.uniform(1.5 * KM, 12 * KM)
            # GM/d² is the peak: 6–20 mGal directly above each mass
            gm = rng.choice([-1.0, 1.0]) * rng.uniform(6e-5, 2e-4) * below ** 2
            lat, lon = self.to_latlon(x, y)
            depth = A_WGS84 - (self.r0 - below)
            out.append((lat, lon, depth, gm))
        return out


STRAPDOWN_GRADES = ("navigation", "tactical")
STRAPDOWN_TIE_AFTER_S = 180.0  # s along a tie line to its base value: 2 min past the 60 s alignment

# The airframe of a strapdown block line: the attitude and mounting of
# host/scenarios/strapdown_*.ini (trim pitch, light turbulence in roll and pitch, the IMU
# mounted 0.1° and −0.2° off in roll and pitch, the antenna 1.5 m above it).
STRAPDOWN_AIRFRAME = ["pitch = 2", "roll_amplitude = 1.0", "roll_period = 7", "pitch_amplitude = 0.5",
                      "pitch_period = 11", "misalignment = 0.1, -0.2, 0.0 ; deg: roll, pitch, yaw",
                      "lever_arm = 0.5, 0.0, -1.5    ; m, body axes frd, IMU to antenna"]


def scenario_text(b, name, x0, y0, heading, length, masses, bias, drift, seed, strapdown=None):
    """The gis sim scenario of one line of the block: its start, heading and length, the block's
    masses, the accelerometer bias and drift of that line, and its seed.

    Parameters
    ----------
    b : Block
    name : str
    x0, y0 : float
        m, the start in the block's frame.
    heading : float
        deg clockwise from North.
    length : float
        m.
    masses : list of tuple
        (lat deg, lon deg, depth m, GM m³/s²).
    bias : float
        m/s².
    drift : float
        m/s² per s.
    seed : int
    strapdown : str, optional
        A grade of gis sim's strapdown IMU (``STRAPDOWN_GRADES``): the line is also written
        as that IMU logs it, at 100 Hz, and bias and drift are not used (the grade's own
        turn-on bias is drawn from the seed).

    Returns
    -------
    str
    """
    lat, lon = b.to_latlon(x0, y0)
    duration = length / b.speed
    imu_rate = 100 if strapdown else 50  # strapdown IMUs log at 100-400 Hz
    lines = [f"# survey block line {name}: written by gistools survey-block (do not edit by hand)",
             "[scenario]", f"duration = {duration:.3f}", f"imu_rate = {imu_rate}", "gnss_rate = 10",
             f"seed = {seed}",
             "[trajectory]", f"lat = {lat:.9f}", f"lon = {lon:.9f}", f"heading = {heading:.1f}",
             f"speed = {b.speed}", f"alt = {b.r0 - A_WGS84:.3f}             ; m above a",
             "vertical_amplitude = 3", "vertical_period = 47.0", "[anomaly]"]
    lines += [f"mass_geo = {la:.9f}, {lo:.9f}, {d:.3f}, {gm:.6g}" for la, lo, d, gm in masses]
    if strapdown:
        lines += ["[strapdown]", f"grade = {strapdown}"] + STRAPDOWN_AIRFRAME
    else:
        lines += ["[imu]", f"accel_bias = 0, 0, {bias:.6g}          ; m/s² (1e-5 m/s² = 1 mGal)",
                  f"accel_drift = 0, 0, {drift:.6g}          ; m/s² per s"]
    lines += ["[solution]", "rate = 10", "time_offset = 0.03", "h_white = 0.03", "h_gm_sigma = 0.03",
              "h_gm_tau = 300", "ne_white = 0.01", "imu_time = gps-seconds", "pos_time = week"]
    return "\n".join(lines) + "\n"


def truth_dg(masses, lat_gc, lon, radius, lat_gd, h, hosttools):
    """The gravity disturbance the block's truth gives at points: the masses' attraction
    (harmonica, downward positive) plus the library's normal field minus WGS84 normal gravity
    (gis run's dg_ref, by the host library's geodesy).

    Parameters
    ----------
    masses : list of tuple
    lat_gc, lon : numpy.ndarray
        deg, geocentric.
    radius : numpy.ndarray
        m.
    lat_gd, h : numpy.ndarray
        deg and m, geodetic.
    hosttools : str

    Returns
    -------
    numpy.ndarray
        mGal.
    """
    import harmonica  # heavy (~1 s): only the scoring against the truth needs it
    from choclo.constants import GRAVITATIONAL_CONST  # harmonica's own constant, with it
    lib = ctypes.CDLL(hosttools)
    for fn in (lib.geo_normal_gravity_j2, lib.geo_normal_gravity_ellipsoid):
        fn.argtypes = [ctypes.c_double, ctypes.c_double]
        fn.restype = ctypes.c_double
    m = np.asarray(masses, dtype=float)
    points = (m[:, 1], m[:, 0], A_WGS84 - m[:, 2])
    shape = np.shape(lat_gd)
    gz = harmonica.point_gravity((np.ravel(lon), np.ravel(lat_gc), np.ravel(radius)), points,
                                 m[:, 3] / GRAVITATIONAL_CONST, field="g_z", coordinate_system="spherical",
                                 parallel=False)
    dg_ref = np.array([1e5 * (lib.geo_normal_gravity_j2(math.radians(la), hh)
                              - lib.geo_normal_gravity_ellipsoid(math.radians(la), hh))
                       for la, hh in zip(np.ravel(lat_gd), np.ravel(h))])
    out = gz + dg_ref
    return float(out[0]) if shape == () else out.reshape(shape)


def write_block(out, n_lines=12, n_ties=4, seed=7, hosttools=None, strapdown=None):
    """Write a survey block: one scenario per line, the masses (truth.csv) and the manifest
    (survey.toml) with tie values from the truth.

    Parameters
    ----------
    out : str
    n_lines, n_ties, seed : int
    hosttools : str, optional
        The host library, for the ties' truth values.
    strapdown : str, optional
        A strapdown grade (``STRAPDOWN_GRADES``): the lines are flown with that IMU and the
        manifest names their body-frame logs. The geometry, the field, the GNSS and the
        seeds are those of the platform block of the same seed.

    Returns
    -------
    (Block, list)
        The geometry and the masses.
    """
    if strapdown is not None and strapdown not in STRAPDOWN_GRADES:
        raise ValueError(f"strapdown grade {strapdown!r}: expected one of {', '.join(STRAPDOWN_GRADES)}")
    rng = np.random.default_rng(seed)
    b = Block(n_lines=n_lines, n_ties=n_ties)
    masses = b.masses(rng)
    os.makedirs(out, exist_ok=True)
    manifest = ['# gistools survey manifest: lines simulated by gis sim from the .ini beside it',
                '# (make survey), paths relative to this file', '[survey]', 'name = "block A"',
                'truth = "truth.csv"   # the masses, for scoring (not needed to process)']
    for k, (name, x0, y0, heading, length) in enumerate(b.lines()):
        bias = rng.choice([-1.0, 1.0]) * rng.uniform(0.1, 2.0) * 1e-5
        drift = rng.uniform(-0.5, 0.5) * 1e-5 / 3600.0
        with open(os.path.join(out, f"{name}.ini"), "w") as fh:
            fh.write(scenario_text(b, name, x0, y0, heading, length, masses, bias, drift, seed * 100 + k,
                                   strapdown))
        imu = "imu_body.csv" if strapdown else "imu.csv"
        about = (f"# a {strapdown}-grade strapdown IMU: its bias is drawn by gis sim (imu_body.csv's header)"
                 if strapdown else
                 f"# simulated accelerometer bias {bias / 1e-5:+.3f} mGal, drift {drift / 1e-5 * 3600:+.3f} mGal/h")
        manifest += ["", "[[line]]", f'name = "{name}"', f'imu = "{name}/{imu}"', f'gnss = "{name}/gnss.pos"', about]
    # base values: the field at the start of the first and third tie lines; a strapdown
    # line's estimate begins after the front end's alignment (60 s, gis run's default), so
    # its base value is taken 180 s along the line, where the smoother has converged
    along = STRAPDOWN_TIE_AFTER_S * b.speed if strapdown else 0.0
    for name, x0, y0, heading, _length in [l for l in b.lines() if l[0] in ("T1", "T3")]:
        x0 += along * math.sin(math.radians(heading))
        y0 += along * math.cos(math.radians(heading))
        lat_gc, lon = b.to_latlon(x0, y0)
        c = math.radians(lat_gc)
        xyz = (b.r0 * math.cos(c) * math.cos(math.radians(lon)), b.r0 * math.cos(c) * math.sin(math.radians(lon)),
               b.r0 * math.sin(c))
        lat_gd, lon_gd, h = pymap3d.ecef2geodetic(*xyz)
        dg = truth_dg(masses, lat_gc, lon, b.r0, lat_gd, h, hosttools)
        where = f"{along / KM:.1f} km along" if along else "at the start of"
        manifest += ["", "[[tie]]", f"# base value {where} {name}", f"lat = {lat_gd:.8f}",
                     f"lon = {lon_gd:.8f}", f"h = {h:.2f}", f"dg = {dg:.4f}"]
    with open(os.path.join(out, "truth.csv"), "w") as fh:
        fh.write("# point masses of the block: geocentric lat, lon (deg), depth below a (m), GM (m^3/s^2)\n"
                 "lat,lon,depth,gm\n")
        for la, lo, d, gm in masses:
            fh.write(f"{la:.9f},{lo:.9f},{d:.3f},{gm:.6g}\n")
    with open(os.path.join(out, "survey.toml"), "w") as fh:
        fh.write("\n".join(manifest) + "\n")
    return b, masses


def main(argv=None):
    """``gistools survey-block DIR``: the shipped survey block written to DIR (make survey).

    Parameters
    ----------
    argv : list of str, optional
        ``DIR [--lines N] [--ties N] [--seed N] [--strapdown GRADE] [--hosttools PATH]``.

    Returns
    -------
    int
        0.
    """
    ap = argparse.ArgumentParser(prog="gistools survey-block", description=__doc__.split("\n\n")[0])
    ap.add_argument("dir")
    ap.add_argument("--lines", type=int, default=12)
    ap.add_argument("--ties", type=int, default=4)
    ap.add_argument("--seed", type=int, default=7)
    ap.add_argument("--strapdown", choices=STRAPDOWN_GRADES,
                    help="fly the lines with a strapdown IMU of this grade at 100 Hz (body-frame logs)")
    ap.add_argument("--hosttools", default=os.path.join(os.environ.get("BUILD", "build"), "libgis_hosttools.so"),
                    help="the host library's geodesy (make builds it), for the tie values")
    a = ap.parse_args(argv)
    write_block(a.dir, a.lines, a.ties, a.seed, a.hosttools, a.strapdown)
    imu = f", {a.strapdown}-grade strapdown IMU" if a.strapdown else ""
    print(f"gistools survey-block: {a.lines} lines, {a.ties} ties{imu} -> {a.dir}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
