"""ctypes mirror of the public C structs and prototypes of libsplitsum.so (include/splitsum/*.h).

Each Structure follows its header field by field, in order: a change to a public struct must be
made here too (python/tests/test_splitsum.py compares results with the C CLI, which catches a
drifted layout). Only what the module uses is declared.
"""
import ctypes
import ctypes.util
import os

c_int, c_double, c_float, c_size_t, c_char_p, c_void_p = (
    ctypes.c_int, ctypes.c_double, ctypes.c_float, ctypes.c_size_t, ctypes.c_char_p, ctypes.c_void_p)

SS_MAX_LEVELS = 16  # cubemap.h
SS_SH_MAX_COEFFS = 64  # sh.h: 8 bands
SS_ERROR_MESSAGE_MAX = 512  # error.h
SS_ERR_INTERRUPTED = 7


class Error(ctypes.Structure):  # ss_error
    _fields_ = [("code", c_int), ("message", ctypes.c_char * SS_ERROR_MESSAGE_MAX)]


class Cubemap(ctypes.Structure):  # ss_cubemap
    _fields_ = [("size", c_int), ("levels", c_int),
                ("level", ctypes.POINTER(c_float) * SS_MAX_LEVELS), ("data", ctypes.POINTER(c_float))]


class Image(ctypes.Structure):  # ss_image
    _fields_ = [("width", c_int), ("height", c_int), ("channels", c_int), ("data", ctypes.POINTER(c_float))]


class Limits(ctypes.Structure):  # ss_limits
    _fields_ = [("max_face_size", c_int), ("max_image_side", c_int), ("max_bytes", c_size_t)]


class LoadOptions(ctypes.Structure):  # ss_load_options
    _fields_ = [("layout", c_int), ("face_size", c_int), ("rotate_deg", c_double), ("all_levels", c_int),
                ("level0_only", c_int), ("limits", Limits)]


class LoadReport(ctypes.Structure):  # ss_load_report
    _fields_ = [("format", ctypes.c_char * 8), ("layout", c_int), ("source_width", c_int),
                ("source_height", c_int), ("negative", ctypes.c_longlong), ("nan", ctypes.c_longlong),
                ("inf", ctypes.c_longlong), ("levels_json", ctypes.c_char * 2048)]


PROGRESS = ctypes.CFUNCTYPE(None, c_void_p, c_double)


class PrefilterOptions(ctypes.Structure):  # ss_prefilter_options
    _fields_ = [("lobe", c_int), ("mapping", c_int), ("weight", c_int), ("method", c_int),
                ("size", c_int), ("levels", c_int), ("samples", c_int),
                ("level_samples", c_int * SS_MAX_LEVELS),
                ("sequence", c_int), ("decorrelation", c_int), ("frame", c_int), ("pyramid", c_int),
                ("fis", c_int), ("lod_bias", c_double), ("fis_average_omega", c_int),
                ("horizon_reject", c_int), ("tolerance", c_double), ("seed", ctypes.c_uint32),
                ("threads", c_int), ("executor", c_void_p), ("cancel", ctypes.POINTER(c_int)),
                ("progress", PROGRESS), ("progress_user", c_void_p),
                ("cache_dir", ctypes.c_char_p), ("warning", c_void_p), ("warning_user", c_void_p),
                ("fast_context", c_void_p),
                ("roughness", ctypes.POINTER(c_double)), ("target_error", c_double)]


class LutOptions(ctypes.Structure):  # ss_lut_options
    _fields_ = [("size", c_int), ("layout", c_int), ("x_axis", c_int), ("channels", ctypes.c_uint),
                ("charlie_visibility", c_int), ("endpoints", c_int), ("threads", c_int), ("executor", c_void_p)]


class SH(ctypes.Structure):  # ss_sh
    _fields_ = [("bands", c_int), ("c", (c_double * 3) * SS_SH_MAX_COEFFS)]


class SaveOptions(ctypes.Structure):  # ss_save_options
    _fields_ = [("format", c_int), ("pixel", c_int), ("kv", c_void_p), ("kv_count", c_int)]


def _find():
    """SPLITSUM_LIBRARY (a path) first, then the loader's search path."""
    path = os.environ.get("SPLITSUM_LIBRARY")
    if path:
        return path
    return ctypes.util.find_library("splitsum") or "libsplitsum.so.0"


P = ctypes.POINTER
_PROTOTYPES = {
    "ss_load_options_default": (None, [P(LoadOptions)]),
    "ss_load_environment": (c_int, [c_char_p, P(LoadOptions), P(Cubemap), P(LoadReport), P(Error)]),
    "ss_cubemap_alloc": (c_int, [P(Cubemap), c_int, c_int, P(Error)]),
    "ss_cubemap_free": (None, [P(Cubemap)]),
    "ss_cubemap_build_mips": (None, [P(Cubemap), c_int]),
    "ss_cubemap_from_level": (c_int, [P(Cubemap), c_int, P(Cubemap), P(Error)]),
    "ss_sanitize": (None, [P(c_float), c_size_t, c_void_p]),
    "ss_level_size": (c_int, [c_int, c_int]),
    "ss_prefilter_options_default": (None, [P(PrefilterOptions)]),
    "ss_prefilter_level_roughness": (c_double, [P(PrefilterOptions), c_int, c_int]),
    "ss_prefilter": (c_int, [P(Cubemap), P(PrefilterOptions), P(Cubemap), P(Error)]),
    "ss_reference": (c_int, [P(Cubemap), P(PrefilterOptions), P(Cubemap), P(Error)]),
    "ss_parse_lobe": (c_int, [c_char_p]),
    "ss_parse_mapping": (c_int, [c_char_p]),
    "ss_parse_method": (c_int, [c_char_p]),
    "ss_parse_weight": (c_int, [c_char_p]),
    "ss_lut_options_default": (None, [P(LutOptions)]),
    "ss_lut_compute": (c_int, [P(LutOptions), P(Image), P(Error)]),
    "ss_parse_lut_layout": (c_int, [c_char_p]),
    "ss_parse_lut_channels": (ctypes.c_uint, [c_char_p]),
    "ss_image_free": (None, [P(Image)]),
    "ss_sh_project": (c_int, [P(Cubemap), c_int, c_int, c_int, c_void_p, P(SH), P(Error)]),
    "ss_sh_to_irradiance": (None, [P(SH)]),
    "ss_sh_auto_window": (c_double, [P(SH)]),
    "ss_sh_apply_window": (None, [P(SH), c_int, c_double]),
    "ss_parse_sh_window": (c_int, [c_char_p]),
    "ss_save_options_default": (None, [P(SaveOptions)]),
    "ss_save_cubemap": (c_int, [c_char_p, P(Cubemap), P(SaveOptions), P(Error)]),
    "ss_parse_engine": (c_int, [c_char_p]),
    "ss_engine_levels": (c_int, [c_int, c_int]),
    "ss_engine_roughness": (c_double, [c_int, c_int, c_int, c_int]),
    "ss_save_filament_ktx": (c_int, [c_char_p, P(Cubemap), P(SH), P(Error)]),
    "ss_save_babylon_env": (c_int, [c_char_p, P(Cubemap), P(SH), P(Error)]),
    "ss_save_gltf_ibl": (c_int, [c_char_p, c_char_p, P(Cubemap), P(SH), P(Error)]),
    "ss_gltf_ibl_levels": (c_int, [c_int]),
    "ss_prefilter_options_size": (c_size_t, []),
}


def load_library():
    lib = ctypes.CDLL(_find())
    for name, (res, args) in _PROTOTYPES.items():
        fn = getattr(lib, name)
        fn.restype, fn.argtypes = res, args
    # The mirror above must match the library's struct, or every call would read past it.
    size = lib.ss_prefilter_options_size()
    if size != ctypes.sizeof(PrefilterOptions):
        raise RuntimeError("splitsum: the library's ss_prefilter_options is %d bytes, this module's mirror %d: "
                           "python/splitsum/_native.py does not match the library" % (size, ctypes.sizeof(PrefilterOptions)))
    return lib
