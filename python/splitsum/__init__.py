"""splitsum for Python: numpy arrays in and out over the shared C library (libsplitsum.so).

    import splitsum
    env = splitsum.load("sky.hdr")                  # (6, N, N, 4) float32, faces +X -X +Y -Y +Z -Z
    ggx = splitsum.prefilter(env, size=128)         # list of (6, w, w, 4) arrays, one per level
    dfg = splitsum.lut(size=128)                    # (N, N, C) float32, rows = roughness
    sh = splitsum.sh(env)                           # (9, 3) irradiance coefficients
    out = splitsum.bake(env, progress=print)        # what `splitsum bake` computes, in memory

Conventions are the C library's (include/splitsum/cubemap.h, lut.h, sh.h): face order, texel
orientation (rows top to bottom), linear scene-referred RGBA with A = 1. The library is found
through SPLITSUM_LIBRARY (a path to libsplitsum.so) or the loader's search path.
progress(fraction) is called from the calling thread with the overall fraction done; if it
raises, the run is cancelled and the exception propagates.
"""
import ctypes

import numpy as np

from . import _native as N

__all__ = ["SplitsumError", "load", "prefilter", "bake", "lut", "sh", "save_cubemap", "level_roughness",
           "engine_roughness", "save_filament_ktx", "save_babylon_env", "gltf_ibl_levels", "save_gltf_ibl"]

_lib = None


def _l():
    global _lib
    if _lib is None:
        _lib = N.load_library()
    return _lib


class SplitsumError(RuntimeError):
    """A failed library call: .code is the ss_status, the message names the file or argument."""

    def __init__(self, code, message):
        super().__init__(message)
        self.code = code


def _check(status, err):
    if status != 0:
        raise SplitsumError(status, err.message.decode("utf-8", "replace"))


def _parse(fn, name, what):
    v = getattr(_l(), fn)(name.encode())
    if v < 0:
        raise ValueError(f"unknown {what} '{name}'")
    return v


# ---- cubemaps between numpy and ss_cubemap ----

def _levels_out(cm):
    """Copies every level of an ss_cubemap into (6, w, w, 4) float32 arrays."""
    out = []
    for k in range(cm.levels):
        w = _l().ss_level_size(cm.size, k)
        a = np.ctypeslib.as_array(cm.level[k], shape=(6, w, w, 4))
        out.append(a.copy())
    return out


class _Cube:
    """An ss_cubemap owned by Python: level 0 from an array, mips rebuilt as the loader does."""

    def __init__(self, arr=None):
        self.cm = N.Cubemap()
        if arr is None:
            return
        if isinstance(arr, (list, tuple)):
            arr = arr[0]
        a = np.asarray(arr, dtype=np.float32)
        if a.ndim != 4 or a.shape[0] != 6 or a.shape[1] != a.shape[2] or a.shape[3] not in (3, 4):
            raise ValueError(f"a cubemap is a (6, N, N, 3 or 4) array, got shape {a.shape}")
        err = N.Error()
        _check(_l().ss_cubemap_alloc(ctypes.byref(self.cm), a.shape[1], 0, ctypes.byref(err)), err)
        dst = np.ctypeslib.as_array(self.cm.level[0], shape=(6, a.shape[1], a.shape[1], 4))
        dst[..., :3] = a[..., :3]
        dst[..., 3] = 1.0
        # the C readers' invariant (cubemap.h): no negative or non-finite radiance
        _l().ss_sanitize(self.cm.level[0], 6 * a.shape[1] * a.shape[1], None)
        _l().ss_cubemap_build_mips(ctypes.byref(self.cm), 0)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        _l().ss_cubemap_free(ctypes.byref(self.cm))


def load(path, face_size=0, rotate=0.0, all_levels=False):
    """Reads an environment (.hdr/.exr equirect, cross, faces pattern, KTX2/DDS cube, or
    "builtin:sky") as the CLI does. Returns level 0 as (6, N, N, 4) float32, or with
    all_levels=True every level stored in a KTX2/DDS cube as a list."""
    opt, err = N.LoadOptions(), N.Error()
    _l().ss_load_options_default(ctypes.byref(opt))
    opt.face_size, opt.rotate_deg, opt.all_levels = int(face_size), float(rotate), int(bool(all_levels))
    with _Cube() as c:
        _check(_l().ss_load_environment(str(path).encode(), ctypes.byref(opt), ctypes.byref(c.cm), None,
                                        ctypes.byref(err)), err)
        levels = _levels_out(c.cm)
    return levels if all_levels else levels[0]


def level_roughness(levels, mapping="linear"):
    """Perceptual roughness of each of `levels` levels under a named mapping."""
    opt = N.PrefilterOptions()
    _l().ss_prefilter_options_default(ctypes.byref(opt))
    opt.mapping = _parse("ss_parse_mapping", mapping, "mapping")
    return [_l().ss_prefilter_level_roughness(ctypes.byref(opt), k, levels) for k in range(levels)]


class _Progress:
    """Maps a library run's 0..1 onto [start, start + span] of the caller's callback, and turns
    an exception in the callback into the library's cancel flag."""

    def __init__(self, fn, start=0.0, span=1.0):
        self.fn, self.start, self.span, self.exc = fn, start, span, None
        self.cancel = ctypes.c_int(0)
        self.c = N.PROGRESS(self._call) if fn else N.PROGRESS()

    def _call(self, _user, fraction):
        if self.exc is not None:
            return
        try:
            self.fn(self.start + self.span * fraction)
        except BaseException as e:  # noqa: B902 - re-raised after the library returns
            self.exc = e
            self.cancel.value = 1

    def check(self, status, err):
        if self.exc is not None:
            raise self.exc
        _check(status, err)


def _prefilter_cube(src, lobe, size, levels, mapping, roughness, method, weight, threads, prog, reference=False):
    opt, err, out = N.PrefilterOptions(), N.Error(), N.Cubemap()
    _l().ss_prefilter_options_default(ctypes.byref(opt))
    opt.lobe = _parse("ss_parse_lobe", lobe, "lobe")
    opt.mapping = _parse("ss_parse_mapping", mapping, "mapping")
    opt.method = _parse("ss_parse_method", method, "method")
    opt.weight = _parse("ss_parse_weight", weight, "weight")
    opt.size, opt.threads = int(size or 0), int(threads)
    rough = None
    if roughness is not None:
        r = [float(x) for x in roughness]
        if levels and levels != len(r):
            raise ValueError("levels and len(roughness) differ")
        levels = len(r)
        rough = (ctypes.c_double * len(r))(*r)
        opt.roughness = ctypes.cast(rough, ctypes.POINTER(ctypes.c_double))
    opt.levels = int(levels or 0)
    opt.cancel = ctypes.pointer(prog.cancel)
    opt.progress = prog.c
    fn = _l().ss_reference if reference else _l().ss_prefilter
    st = fn(ctypes.byref(src.cm), ctypes.byref(opt), ctypes.byref(out), ctypes.byref(err))
    prog.check(st, err)
    try:
        return _levels_out(out)
    finally:
        _l().ss_cubemap_free(ctypes.byref(out))


def prefilter(cube, lobe="ggx", size=0, levels=0, mapping="linear", roughness=None, method="default",
              weight="karis", threads=0, progress=None, reference=False):
    """LD cubemap of `cube` ((6, N, N, 3|4) array) as ss_prefilter (or ss_reference) computes it.
    roughness: explicit per-level perceptual roughness (overrides mapping; sets the level count).
    Returns a list of (6, w, w, 4) float32 arrays, level 0 first."""
    with _Cube(cube) as src:
        return _prefilter_cube(src, lobe, size, levels, mapping, roughness, method, weight, threads,
                               _Progress(progress), reference)


def lut(size=128, layout="multiscatter", channels="ggx", threads=0, texel="centres"):
    """The FGD table (lut.h) as (size, size, C) float32: row j = roughness, column i = n.v, at
    texel centres ((i + 0.5) / N) or with texel="endpoints" at i / (N - 1) (as bake writes it)."""
    if texel not in ("centres", "endpoints"):
        raise ValueError(f"unknown texel placement '{texel}' (centres or endpoints)")
    opt, err, img = N.LutOptions(), N.Error(), N.Image()
    _l().ss_lut_options_default(ctypes.byref(opt))
    opt.size, opt.threads = int(size), int(threads)
    opt.endpoints = 1 if texel == "endpoints" else 0
    opt.layout = _parse("ss_parse_lut_layout", layout, "lut layout")
    opt.channels = _l().ss_parse_lut_channels(channels.encode())
    if opt.channels == 0:
        raise ValueError(f"unknown lut channels '{channels}'")
    _check(_l().ss_lut_compute(ctypes.byref(opt), ctypes.byref(img), ctypes.byref(err)), err)
    try:
        a = np.ctypeslib.as_array(img.data, shape=(img.height, img.width, img.channels))
        return a.copy()
    finally:
        _l().ss_image_free(ctypes.byref(img))


def _sh_of(src, bands, irradiance, window, cutoff, threads):
    s, err = N.SH(), N.Error()
    _check(_l().ss_sh_project(ctypes.byref(src.cm), 0, int(bands), int(threads), None, ctypes.byref(s),
                              ctypes.byref(err)), err)
    if irradiance:
        _l().ss_sh_to_irradiance(ctypes.byref(s))
    w = _parse("ss_parse_sh_window", window, "sh window")
    if window == "auto":
        _l().ss_sh_auto_window(ctypes.byref(s))
    elif window != "none":
        _l().ss_sh_apply_window(ctypes.byref(s), w, float(cutoff or bands + 1))
    n = bands * bands
    return np.array([[s.c[i][ch] for ch in range(3)] for i in range(n)], dtype=np.float64)


def sh(cube, bands=3, irradiance=True, window="auto", cutoff=0.0, threads=0):
    """SH coefficients (bands^2, 3) of `cube`, order l(l+1)+m (sh.h); irradiance E_lm by default,
    with the auto (non-negative) Hann window as `splitsum bake` writes sh.json."""
    with _Cube(cube) as src:
        return _sh_of(src, bands, irradiance, window, cutoff, threads)


def bake(source, size=0, charlie_size=0, lambert_size=0, lut_size=128, threads=0, progress=None):
    """What `splitsum bake` computes, in memory: {"ggx", "charlie", "lambert": level lists,
    "sh": (9, 3) irradiance, "dfg": (lut_size, lut_size, 3) multiscatter B, A+B + Charlie with
    its texels at the end points,
    "roughness": {"ggx": [...], "charlie": [...]}}. source: an array or a path for load()."""
    cube = load(source) if isinstance(source, str) else source
    with _Cube(cube) as src:
        n = src.cm.size
        size = size or min(n, 256)
        if size > n:
            raise ValueError(f"size {size} is larger than the source face size {n}")
        charlie_size = charlie_size or min(size, 128)  # as cmd_bake.c: on the fast method
        lambert_size = lambert_size or min(size, 32)
        res = {}
        phases = 5.0
        res["ggx"] = _prefilter_cube(src, "ggx", size, 0, "linear", None, "default", "karis", threads,
                                     _Progress(progress, 0 / phases, 1 / phases))
        # Charlie and Lambert read the pyramid level at (twice) their own size, as cmd_bake.c
        for key, lobe, want, levels, phase in (("charlie", "charlie", charlie_size, 0, 1),
                                               ("lambert", "lambert", lambert_size, 1, 2)):
            small, err = _Cube(), N.Error()
            limit = want if lobe == "charlie" else 2 * want
            _check(_l().ss_cubemap_from_level(ctypes.byref(src.cm), limit, ctypes.byref(small.cm),
                                              ctypes.byref(err)), err)
            with small:
                res[key] = _prefilter_cube(small, lobe, min(want, small.cm.size), levels, "linear", None,
                                           "default", "karis", threads,
                                           _Progress(progress, phase / phases, 1 / phases))
        res["sh"] = _sh_of(src, 3, True, "auto", 0.0, threads)
        if progress:
            progress(4 / phases)
        res["dfg"] = lut(lut_size, "multiscatter", "ggx,charlie", threads, "endpoints")
        if progress:
            progress(1.0)
    res["roughness"] = {k: level_roughness(len(res[k])) for k in ("ggx", "charlie")}
    return res


def engine_roughness(engine, size):
    """The roughness per level an engine ("filament", "babylon", "khronos", "generic") expects
    for a specular cube of face size `size` (splitsum/engines.h)."""
    e = _parse("ss_parse_engine", engine, "engine")
    n = _l().ss_engine_levels(e, int(size))
    return [_l().ss_engine_roughness(e, k, n, int(size)) for k in range(n)]


def _cube_of_levels(levels):
    """An ss_cubemap holding a level list (as prefilter returns); free with ss_cubemap_free."""
    if isinstance(levels, np.ndarray):
        levels = [levels]
    n = levels[0].shape[1]
    cm, err = N.Cubemap(), N.Error()
    _check(_l().ss_cubemap_alloc(ctypes.byref(cm), n, len(levels), ctypes.byref(err)), err)
    for k, a in enumerate(levels):
        w = _l().ss_level_size(n, k)
        if a.shape[:3] != (6, w, w):
            _l().ss_cubemap_free(ctypes.byref(cm))
            raise ValueError(f"level {k} has shape {a.shape}, expected (6, {w}, {w}, 3|4)")
        dst = np.ctypeslib.as_array(cm.level[k], shape=(6, w, w, 4))
        dst[..., :3] = a[..., :3]
        dst[..., 3] = 1.0
    return cm


def _sh_struct(coeffs):
    c = np.asarray(coeffs, dtype=np.float64)
    if c.shape != (9, 3):
        raise ValueError(f"SH coefficients are (9, 3), got {c.shape}")
    s = N.SH()
    s.bands = 3
    for i in range(9):
        for ch in range(3):
            s.c[i][ch] = c[i, ch]
    return s


def _save_engine(fn, path, levels, sh_irradiance):
    cm, err = _cube_of_levels(levels), N.Error()
    try:
        s = None if sh_irradiance is None else ctypes.byref(_sh_struct(sh_irradiance))
        _check(fn(str(path).encode(), ctypes.byref(cm), s, ctypes.byref(err)), err)
    finally:
        _l().ss_cubemap_free(ctypes.byref(cm))


def save_filament_ktx(path, levels, sh_irradiance=None):
    """Filament's KTX1 IBL (or skybox without SH) as `bake --target filament` writes it; the
    levels should be filtered at engine_roughness("filament", size)."""
    _save_engine(_l().ss_save_filament_ktx, path, levels, sh_irradiance)


def save_babylon_env(path, levels, sh_irradiance):
    """Babylon's .env as `bake --target babylon` writes it; levels: the full chain, filtered at
    engine_roughness("babylon", size); sh_irradiance: (9, 3) irradiance as sh() returns."""
    _save_engine(_l().ss_save_babylon_env, path, levels, sh_irradiance)


def gltf_ibl_levels(size):
    """The level count EXT_lights_image_based gets for face size `size` (down to 16 x 16); the
    levels sit at linear roughness, prefilter(..., levels=gltf_ibl_levels(size))."""
    return _l().ss_gltf_ibl_levels(int(size))


def save_gltf_ibl(folder, name, levels, sh_irradiance):
    """glTF EXT_lights_image_based as `bake --target khronos` writes it: folder/name.gltf and its
    RGBD face PNGs; sh_irradiance: (9, 3) irradiance as sh() returns."""
    cm, err = _cube_of_levels(levels), N.Error()
    try:
        _check(_l().ss_save_gltf_ibl(str(folder).encode(), str(name).encode(), ctypes.byref(cm),
                                     ctypes.byref(_sh_struct(sh_irradiance)), ctypes.byref(err)), err)
    finally:
        _l().ss_cubemap_free(ctypes.byref(cm))


def save_cubemap(path, levels, pixel="rgba16f"):
    """Writes a level list (as prefilter returns) through ss_save_cubemap (KTX2 / DDS / EXR / HDR by
    extension), atomically. pixel: "rgba16f" or "rgba32f"."""
    cm, err = _cube_of_levels(levels), N.Error()
    try:
        opt = N.SaveOptions()
        _l().ss_save_options_default(ctypes.byref(opt))
        opt.pixel = {"rgba16f": 0, "rgba32f": 1}[pixel]
        _check(_l().ss_save_cubemap(str(path).encode(), ctypes.byref(cm), ctypes.byref(opt), ctypes.byref(err)), err)
    finally:
        _l().ss_cubemap_free(ctypes.byref(cm))
