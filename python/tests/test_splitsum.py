"""python/splitsum against the C library as the CLI runs it: the same inputs through both must give
the same numbers (bit for bit where the file is 32-bit float, to half precision where it is half)."""
import json
import os
import re
import subprocess

import numpy as np
import pytest

import splitsum

SKY = "builtin:sky"


def run(*args):
    subprocess.run([str(a) for a in args], check=True, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)


@pytest.fixture(scope="module")
def sky():
    return splitsum.load(SKY, face_size=32)


def test_load_matches_cli_cube(cli, tmp_path):
    # the CLI's level of roughness 0 is its loaded source, written as a float KTX2 cube: reading
    # it back gives our loaded array exactly
    out = tmp_path / "src.ktx2"
    run(cli, "prefilter", SKY, "--levels", "1", "--method", "convolve", "--pixel", "rgba32f", "-o", out, "--quiet")
    back = splitsum.load(out, all_levels=True)
    ours = splitsum.load(SKY)
    assert back[0].shape == ours.shape == (6, 256, 256, 4)
    assert np.array_equal(back[0], ours)


@pytest.mark.parametrize("lobe,mapping,method", [("ggx", "linear", "default"), ("ggx", "filament", "convolve"),
                                                 ("charlie", "linear", "default")])
def test_prefilter_matches_cli(cli, tmp_path, sky, lobe, mapping, method):
    src = tmp_path / "src.ktx2"
    splitsum.save_cubemap(src, [sky], pixel="rgba32f")
    out = tmp_path / "ld.ktx2"
    run(cli, "prefilter", src, "--size", "16", "--lobe", lobe, "--mapping", mapping, "--method", method,
        "--pixel", "rgba32f", "-o", out, "--quiet", "--threads", "2")
    c = splitsum.load(out, all_levels=True)
    p = splitsum.prefilter(sky, lobe=lobe, size=16, mapping=mapping, method=method, threads=1)
    assert len(c) == len(p) == 5
    for a, b in zip(c, p):
        assert np.max(np.abs(a - b)) == 0.0  # bit-identical for any thread count (prefilter.h)


def test_explicit_roughness_equals_mapping(sky):
    # an explicit per-level schedule is the mapping's when it lists the mapping's values
    r = splitsum.level_roughness(5, "filament")
    assert r[1] == pytest.approx(1 - np.sqrt(1 - 0.25))
    a = splitsum.prefilter(sky, size=16, mapping="filament", method="convolve")
    b = splitsum.prefilter(sky, size=16, roughness=r)
    for x, y in zip(a, b):
        assert np.array_equal(x, y)
    # and a different schedule gives different levels
    c = splitsum.prefilter(sky, size=16, roughness=[0, 0.5, 0.6, 0.7, 0.8])
    assert np.max(np.abs(c[1] - a[1])) > 1e-2


def test_lut_matches_cli(cli, tmp_path):
    out = tmp_path / "dfg.h"
    run(cli, "lut", "-o", out, "--size", "16", "--channels", "ggx,charlie", "--pixel", "rgba32f")
    body = out.read_text().split("] = {", 1)[1]
    c = np.array([float(x) for x in re.findall(r"(-?[0-9.]+e[-+][0-9]+)f", body)], dtype=np.float32)
    p = splitsum.lut(16, channels="ggx,charlie")
    assert p.shape == (16, 16, 3)
    assert np.array_equal(c, p.reshape(-1))
    # bake's table: texels at the end points, as `lut --texel endpoints`
    out = tmp_path / "dfg_e.h"
    run(cli, "lut", "-o", out, "--size", "16", "--channels", "ggx,charlie", "--pixel", "rgba32f", "--texel", "endpoints")
    body = out.read_text().split("] = {", 1)[1]
    c = np.array([float(x) for x in re.findall(r"(-?[0-9.]+e[-+][0-9]+)f", body)], dtype=np.float32)
    e = splitsum.lut(16, channels="ggx,charlie", texel="endpoints")
    assert np.array_equal(c, e.reshape(-1)) and not np.array_equal(e, p)
    with pytest.raises(ValueError):
        splitsum.lut(16, texel="middle")


def test_sh_matches_cli(cli, tmp_path, sky):
    src = tmp_path / "src.ktx2"
    splitsum.save_cubemap(src, [sky], pixel="rgba32f")
    res = subprocess.run([cli, "sh", str(src), "--window", "auto"], check=True, capture_output=True, text=True)
    c = np.array(json.loads(res.stdout)["coefficients"])
    p = splitsum.sh(sky)
    assert p.shape == (9, 3)
    assert np.max(np.abs(c - p) / np.maximum(np.abs(p), 1e-3)) < 1e-6  # the CLI prints 9 digits


def test_bake_matches_cli(cli, tmp_path):
    out = tmp_path / "bake"
    run(cli, "bake", "-o", out, "--size", "32", "--quiet", "--threads", "2")
    seen = []
    p = splitsum.bake(splitsum.load(SKY, face_size=32), size=32, progress=seen.append)
    assert seen == sorted(seen) and seen[-1] == 1.0 and len(seen) >= 5  # at least one per phase
    for name in ("ggx", "charlie", "lambert"):
        c = splitsum.load(out / f"{name}.ktx2", all_levels=True)  # RGBA16F: half precision
        assert len(c) == len(p[name])
        for a, b in zip(c, p[name]):
            rel = np.max(np.abs(a[..., :3] - np.minimum(b[..., :3], 65504)) / np.maximum(b[..., :3], 1e-3))
            assert rel < 1e-3, (name, rel)
    sh = np.array(json.loads((out / "sh.json").read_text())["coefficients"])
    assert np.max(np.abs(sh - p["sh"]) / np.maximum(np.abs(p["sh"]), 1e-3)) < 1e-6
    manifest = json.loads((out / "manifest.json").read_text())
    ggx = [f for f in manifest["files"] if f["file"] == "ggx.ktx2"][0]
    assert ggx["splitsum.levels"]["roughness"] == pytest.approx(p["roughness"]["ggx"], abs=1e-4)


def test_progress_exception_cancels(sky):
    calls = []

    def stop(f):
        calls.append(f)
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        splitsum.prefilter(sky, size=16, method="convolve", progress=stop)
    assert len(calls) == 1  # the first report cancels: no further levels ran


def test_errors_name_the_input(tmp_path):
    bad = tmp_path / "bad.hdr"
    bad.write_bytes(b"not an hdr")
    with pytest.raises(splitsum.SplitsumError) as e:
        splitsum.load(bad)
    assert str(bad) in str(e.value) and e.value.code != 0
    with pytest.raises(ValueError):
        splitsum.prefilter(np.zeros((6, 4, 5, 4), np.float32))
    with pytest.raises(ValueError):
        splitsum.prefilter(np.zeros((6, 4, 4, 4), np.float32), lobe="phong")
    with pytest.raises(splitsum.SplitsumError):
        splitsum.prefilter(np.zeros((6, 4, 4, 4), np.float32), size=2, roughness=[0, 2.0])
    # no partial output: a failed save leaves nothing behind
    target = tmp_path / "no" / "dir" / "x.ktx2"
    with pytest.raises(splitsum.SplitsumError):
        splitsum.save_cubemap(target, [np.zeros((6, 2, 2, 4), np.float32)])
    assert not target.parent.exists()


def test_real_map_sh(cli, tmp_path):
    data = os.environ.get("SS_SHARED_DATA", "")
    path = os.path.join(data, "env", "piz_half", "pmndrs_studio_512.exr")
    if not os.path.exists(path):
        pytest.skip(f"{path} absent: the real-map comparison needs ../shared/data")
    env = splitsum.load(path, face_size=64)
    res = subprocess.run([cli, "sh", path, "--window", "auto"], check=True, capture_output=True, text=True)
    c = np.array(json.loads(res.stdout)["coefficients"])
    # the CLI projects the loader's default face size; SH of a band-limited map barely depends on it
    p = splitsum.sh(env)
    assert np.max(np.abs(c - p)) / np.max(np.abs(p)) < 2e-2
