"""A thin ctypes binding to the C flight library (build/libgis_py.so, `make test` builds
it), so that Python can drive the real C code epoch by epoch."""
import ctypes
import math
import os

NX = 11


class Input(ctypes.Structure):
    """The C library's gis_input (firmware/include/gis/gis_filter.h), field for field."""
    _fields_ = [("t_sec", ctypes.c_int64), ("t_frac", ctypes.c_double),
                ("f", ctypes.c_double * 3), ("w", ctypes.c_double * 3),
                ("dw", ctypes.c_double * 3), ("has_dw", ctypes.c_int), ("has_gnss", ctypes.c_int),
                ("r", ctypes.c_double), ("rdot", ctypes.c_double), ("rddot", ctypes.c_double),
                ("lat", ctypes.c_double), ("r_sigma", ctypes.c_double),
                ("vh", ctypes.c_double * 2), ("has_vh", ctypes.c_int)]


class Output(ctypes.Structure):
    """The C library's gis_output (firmware/include/gis/gis_filter.h), field for field."""
    _fields_ = [("t_sec", ctypes.c_int64), ("t_frac", ctypes.c_double),
                ("g", ctypes.c_double * 3), ("g_sigma", ctypes.c_double * 3),
                ("f3", ctypes.c_double), ("f3_sigma", ctypes.c_double), ("q", ctypes.c_double * 3),
                ("q_sigma", ctypes.c_double * 3), ("p", ctypes.c_double * 3),
                ("p_sigma", ctypes.c_double * 3), ("tilt", ctypes.c_double * 2),
                ("innovation", ctypes.c_double), ("innovation_sigma", ctypes.c_double),
                ("nis", ctypes.c_double), ("vh_innovation", ctypes.c_double * 2),
                ("vh_innovation_sigma", ctypes.c_double * 2), ("flags", ctypes.c_uint)]


def load(path=None):
    """Load the C flight library's test build (build/libgis_py.so, or $GIS_PYLIB) and declare
    the entry points, checking that gis_input and gis_output have this module's layouts.

    Parameters
    ----------
    path : str, optional

    Returns
    -------
    ctypes.CDLL

    Raises
    ------
    RuntimeError
        When the layouts differ.
    """
    path = path or os.environ.get("GIS_PYLIB") or os.path.join(
        os.path.dirname(__file__), "..", "..", "build", "libgis_py.so")
    lib = ctypes.CDLL(os.path.abspath(path))
    lib.gisb_filter_size.restype = ctypes.c_size_t
    lib.gisb_input_size.restype = ctypes.c_size_t
    lib.gisb_output_size.restype = ctypes.c_size_t
    if lib.gisb_input_size() != ctypes.sizeof(Input) or lib.gisb_output_size() != ctypes.sizeof(Output):
        raise RuntimeError("gis_input/gis_output layouts differ from cbind.py")
    lib.gis_filter_step.argtypes = [ctypes.c_void_p, ctypes.POINTER(Input), ctypes.POINTER(Output)]
    lib.gis_filter_step.restype = ctypes.c_int
    lib.gisb_init_default.argtypes = [ctypes.c_void_p, ctypes.c_int]
    lib.gisb_init_psd.argtypes = [ctypes.c_void_p, ctypes.c_int, ctypes.c_double]
    lib.gisb_state.argtypes = [ctypes.c_void_p, ctypes.c_double * NX, ctypes.c_double * NX]
    return lib


class CFilter:
    """The C flight filter with the default configuration of a scheme, stepped from Python.

    Parameters
    ----------
    scheme : {"dalembert-2d", "radius-3d"}
    lib : ctypes.CDLL, optional
        From ``load``.
    g3_psd_per_m : float, optional
        (m/s²)²/m, another random-walk PSD of g3 than the default.
    """

    def __init__(self, scheme="dalembert-2d", lib=None, g3_psd_per_m=None):
        self.lib = lib or load()
        self.mem = ctypes.create_string_buffer(self.lib.gisb_filter_size())
        s = 1 if scheme == "radius-3d" else 0
        st = (self.lib.gisb_init_default(self.mem, s) if g3_psd_per_m is None
              else self.lib.gisb_init_psd(self.mem, s, g3_psd_per_m))
        if st != 0:
            raise RuntimeError("gis_filter_init failed")

    def step(self, inp):
        """One epoch through gis_filter_step.

        Parameters
        ----------
        inp : dict
            The inputs as gisref takes them (t s, f, w, dw, has_dw, has_gnss, r, rdot, rddot,
            lat rad, r_sigma).

        Returns
        -------
        status : int
        out : Output
        x : list of float
            The error state (NX).
        p_diag : list of float
            The diagonal of its covariance (NX).
        """
        whole = math.floor(inp["t"])
        c = Input(int(whole), inp["t"] - whole, (ctypes.c_double * 3)(*inp["f"]), (ctypes.c_double * 3)(*inp["w"]),
                  (ctypes.c_double * 3)(*inp["dw"]), int(inp["has_dw"]), int(inp["has_gnss"]),
                  inp["r"], inp["rdot"], inp["rddot"], inp["lat"], inp.get("r_sigma", 0.0))
        out = Output()
        st = self.lib.gis_filter_step(self.mem, ctypes.byref(c), ctypes.byref(out))
        x = (ctypes.c_double * NX)()
        p = (ctypes.c_double * NX)()
        self.lib.gisb_state(self.mem, x, p)
        return st, out, list(x), list(p)
