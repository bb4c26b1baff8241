"""Deliberately wrong engine files, each one mistake away from what `splitsum bake --target`
writes, through python/splitsum (the same writers): the engine tests show that each of them
breaks the comparison with `splitsum render` that the correct file passes.

    make_variants.py ENGINE SIZE OUT_DIR [GOOD_SET]
        ENGINE: babylon | filament | khronos | babylon_gltf (EXT_lights_image_based)

writes OUT_DIR/<mistake>.<ext> (khronos: OUT_DIR/<mistake>/, a copy of the sample viewer's set in
GOOD_SET, the bake's khronos/ folder, with the mistake in its cubes; babylon_gltf:
OUT_DIR/<mistake>/ibl.gltf and its faces) for mistake in
    faces     +X and -X exchanged (a wrong face order)
    axis      the environment mirrored in z (a flipped axis: the left/right-handed conversion
              forgotten, or applied twice)
    schedule  the levels filtered at another engine's roughness per level
              (babylon: Filament's; filament: Babylon's; khronos, babylon_gltf: Filament's)
    sh        the SH irradiance scaled by 1 / pi (a wrong SH scale); khronos, which has no SH:
    diffuse   the Lambert cube scaled by 1 / pi (irradiance / pi^2, a wrong diffuse scale)
    unflipped (babylon_gltf) the faces and SH in our own frame, as the KTX2 files hold them: not
              mirrored in x and turned for Babylon's loader (write_gltf_ibl.c)
"""
import os
import shutil
import sys

import numpy as np

import splitsum


def mirror_z(levels):
    """Our radiance at (x, y, -z) in each face (cubemap.h): +Z and -Z trade places, the side
    faces and +-Z are mirrored left-right, +-Y top-bottom."""
    out = []
    for a in levels:
        b = a.copy()
        b[0], b[1] = a[0][:, ::-1], a[1][:, ::-1]
        b[2], b[3] = a[2][::-1], a[3][::-1]
        b[4], b[5] = a[5][:, ::-1], a[4][:, ::-1]
        out.append(b)
    return out


def swap_x(levels):
    return [np.stack([a[1], a[0], a[2], a[3], a[4], a[5]]) for a in levels]


def other_schedule(engine, other, size):
    """The other engine's curve sampled at this engine's level count."""
    rough, wrong = splitsum.engine_roughness(engine, size), splitsum.engine_roughness(other, size)
    return [float(np.interp(k / (len(rough) - 1), np.linspace(0, 1, len(wrong)), wrong)) for k in range(len(rough))]


# the sample viewer's cubes (bake_targets.c), and the tables copied unchanged
KHRONOS_CUBES = ("ggx/specular.ktx2", "charlie/sheen.ktx2", "lambertian/diffuse.ktx2")
KHRONOS_TABLES = ("lut_ggx.png", "lut_charlie.png", "lut_sheen_E.png")


def khronos(size, out, good):
    """Each mistake applied to the cubes bake wrote (read back exactly: RGBA16F round-trips
    through float), the schedule one filtered again from the source."""
    cubes = {f: splitsum.load(os.path.join(good, f), all_levels=True) for f in KHRONOS_CUBES}
    env = splitsum.load("builtin:sky", face_size=size)
    spec = "ggx/specular.ktx2"
    variants = {
        "faces": {f: swap_x(c) for f, c in cubes.items()},
        "axis": {f: mirror_z(c) for f, c in cubes.items()},
        "schedule": {spec: splitsum.prefilter(env, size=size, roughness=other_schedule("khronos", "filament", size))},
        "diffuse": {"lambertian/diffuse.ktx2": [a / np.pi for a in cubes["lambertian/diffuse.ktx2"]]},
    }
    for name, changed in variants.items():
        for f in KHRONOS_CUBES + KHRONOS_TABLES:
            dst = os.path.join(out, name, f)
            os.makedirs(os.path.dirname(dst), exist_ok=True)
            if f in changed:
                splitsum.save_cubemap(dst, changed[f])
            else:
                shutil.copyfile(os.path.join(good, f), dst)


def mirror_x(levels):
    """Our radiance at (-x, y, z): +X and -X trade places, every face mirrored left-right."""
    out = []
    for a in levels:
        b = a[:, :, ::-1].copy()
        b[0], b[1] = a[1][:, ::-1], a[0][:, ::-1]
        out.append(b)
    return out


def gltf_ibl(size, out):
    env = splitsum.load("builtin:sky", face_size=size)
    sh = splitsum.sh(env)
    levels = splitsum.gltf_ibl_levels(size)
    good = splitsum.prefilter(env, size=size, levels=levels)
    wrong = splitsum.level_roughness(levels, mapping="filament")  # cmgen's curve at our level count
    # the writer mirrors x and turns every face (an involution): handing it the cube already so
    # treated writes our own frame
    turned = [a[:, ::-1, ::-1] for a in mirror_x(good)]
    variants = {
        "faces": (swap_x(good), sh),
        "axis": (mirror_z(good), splitsum.sh(mirror_z([env])[0])),
        "schedule": (splitsum.prefilter(env, size=size, roughness=wrong), sh),
        "sh": (good, sh / np.pi),
        "unflipped": (turned, splitsum.sh(mirror_x([env])[0])),
    }
    for name, (lv, coeffs) in variants.items():
        os.makedirs(os.path.join(out, name), exist_ok=True)
        splitsum.save_gltf_ibl(os.path.join(out, name), "ibl", lv, coeffs)


def main():
    engine, size, out = sys.argv[1], int(sys.argv[2]), sys.argv[3]
    os.makedirs(out, exist_ok=True)
    if engine == "khronos":
        return khronos(size, out, sys.argv[4])
    if engine == "babylon_gltf":
        return gltf_ibl(size, out)
    other = {"babylon": "filament", "filament": "babylon"}[engine]
    env = splitsum.load("builtin:sky", face_size=size)
    sh = splitsum.sh(env)
    good = splitsum.prefilter(env, size=size, roughness=splitsum.engine_roughness(engine, size))
    variants = {
        "faces": (swap_x(good), sh),
        "axis": (mirror_z(good), splitsum.sh(mirror_z([env])[0])),
        "schedule": (splitsum.prefilter(env, size=size, roughness=other_schedule(engine, other, size)), sh),
        "sh": (good, sh / np.pi),
    }
    save = {"babylon": (splitsum.save_babylon_env, "env"), "filament": (splitsum.save_filament_ktx, "ktx")}[engine]
    for name, (levels, coeffs) in variants.items():
        save[0](os.path.join(out, f"{name}.{save[1]}"), levels, coeffs)


if __name__ == "__main__":
    main()
