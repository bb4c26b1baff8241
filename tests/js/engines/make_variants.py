"""Deliberately wrong engine files, each one mistake away from what `splitsum bake --target`
writes, through python/splitsum (the same writers): the engine tests show that each of them
breaks the comparison with `splitsum render` that the correct file passes.

    make_variants.py ENGINE SIZE OUT_DIR      (ENGINE: babylon | filament)

writes OUT_DIR/<mistake>.<ext> for mistake in
    faces     +X and -X exchanged (a wrong face order)
    axis      the environment mirrored in z (a flipped axis: the left/right-handed conversion
              forgotten, or applied twice)
    schedule  the levels filtered at another engine's roughness per level
              (babylon: Filament's; filament: Babylon's)
    sh        the SH irradiance scaled by 1 / pi (a wrong SH scale)
"""
import os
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


def main():
    engine, size, out = sys.argv[1], int(sys.argv[2]), sys.argv[3]
    other = {"babylon": "filament", "filament": "babylon"}[engine]
    env = splitsum.load("builtin:sky", face_size=size)
    sh = splitsum.sh(env)
    rough = splitsum.engine_roughness(engine, size)
    good = splitsum.prefilter(env, size=size, roughness=rough)
    wrong = splitsum.engine_roughness(other, size)
    # the other engine's curve sampled at this engine's level count
    wrong = [float(np.interp(k / (len(rough) - 1), np.linspace(0, 1, len(wrong)), wrong)) for k in range(len(rough))]
    variants = {
        "faces": ([np.stack([a[1], a[0], a[2], a[3], a[4], a[5]]) for a in good], sh),
        "axis": (mirror_z(good), splitsum.sh(mirror_z([env])[0])),
        "schedule": (splitsum.prefilter(env, size=size, roughness=wrong), sh),
        "sh": (good, sh / np.pi),
    }
    save = {"babylon": (splitsum.save_babylon_env, "env"), "filament": (splitsum.save_filament_ktx, "ktx")}[engine]
    os.makedirs(out, exist_ok=True)
    for name, (levels, coeffs) in variants.items():
        save[0](os.path.join(out, f"{name}.{save[1]}"), levels, coeffs)


if __name__ == "__main__":
    main()
