"""`splitsum bake --target` files, structurally, and Filament's against cmgen's own output (Debian's
libfilament-tools) on the same map: header, levels, "sh" metadata, face orientation."""
import json
import os
import shutil
import struct
import subprocess

import numpy as np
import pytest

import splitsum

STUDIO = "env/rgbe/pmndrs_studio_512.hdr"


def run(*args):
    subprocess.run([str(a) for a in args], check=True, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)


def ufloat(bits, mbits):
    e, m = (bits >> mbits) & 31, bits & ((1 << mbits) - 1)
    return np.where(e == 0, m / (1 << mbits) * 2.0 ** -14, (1 + m / (1 << mbits)) * 2.0 ** (e.astype(np.float64) - 15))


def read_ktx1(path):
    """KTX 1.1 cube of R11F_G11F_B10F: (header fields, key/values, levels of (6, w, w, 3))."""
    d = open(path, "rb").read()
    assert d[:12] == b"\xabKTX 11\xbb\r\n\x1a\n"
    h = struct.unpack("<13I", d[12:64])
    kv, o = {}, 64
    while o < 64 + h[12]:
        n = struct.unpack("<I", d[o:o + 4])[0]
        key, _, val = d[o + 4:o + 4 + n].partition(b"\0")
        kv[key.decode()] = val.rstrip(b"\0").decode()
        o += 4 + ((n + 3) & ~3)
    levels = []
    for k in range(h[11]):
        size = struct.unpack("<I", d[o:o + 4])[0]
        o += 4
        w = max(1, h[6] >> k)
        assert size == w * w * 4
        faces = []
        for _ in range(6):
            v = np.frombuffer(d[o:o + size], dtype="<u4").reshape(w, w)
            o += (size + 3) & ~3
            faces.append(np.stack([ufloat(v & 0x7FF, 6), ufloat((v >> 11) & 0x7FF, 6), ufloat(v >> 22, 5)], -1))
        levels.append(np.stack(faces))
    assert o == len(d)
    return h, kv, levels


@pytest.fixture(scope="module")
def baked(cli, tmp_path_factory):
    out = tmp_path_factory.mktemp("targets")
    run(cli, "bake", "-o", out, "--size", "32", "--charlie-size", "8", "--lambert-size", "8", "--target",
        "filament,babylon,khronos", "--quiet", "--threads", "2")
    return out


def test_filament_layout(baked):
    h, kv, levels = read_ktx1(baked / "filament" / "filament_ibl.ktx")
    assert h[1:6] == (0x8C3A, 1, 0x1907, 0x8C3A, 0x8C3A) and h[6:12] == (32, 32, 0, 0, 6, 2)
    sh = np.array([[float(x) for x in line.split()] for line in kv["sh"].strip().split("\n")])
    assert sh.shape == (9, 3)
    # Filament's pre-scaled bands reconstruct E(n) / pi: compare with the library's irradiance
    e = splitsum.sh(splitsum.load("builtin:sky", face_size=32))
    k = np.array([0.282095, 0.488603, 0.488603, 0.488603, 1.092548, 1.092548, 0.315392, 1.092548, 0.546274])
    assert np.allclose(sh, e * k[:, None] / np.pi, rtol=1e-5, atol=1e-7)
    text = (baked / "filament" / "sh.txt").read_text().splitlines()
    assert len(text) == 9 and text[0].endswith("// L00, irradiance, pre-scaled base")
    # level k at Filament's roughness (cmgen's lodToPerceptualRoughness): 64 has 3 levels, the
    # middle one at r = 1 - sqrt(1 - 1/2)
    assert splitsum.engine_roughness("filament", 64) == pytest.approx([0, 1 - np.sqrt(0.5), 1])
    hs, kvs, sky = read_ktx1(baked / "filament" / "filament_skybox.ktx")
    assert hs[11] == 1 and kvs == {}


def test_babylon_env_layout(baked):
    d = (baked / "babylon" / "environment.env").read_bytes()
    assert d[:8] == bytes([0x86, 0x16, 0x87, 0x96, 0xF6, 0xD6, 0x96, 0x36])
    end = d.index(b"\0", 8)
    m = json.loads(d[8:end])
    assert m["version"] == 2 and m["width"] == 32 and m["specular"]["lodGenerationScale"] == 0.8
    mips = m["specular"]["mipmaps"]
    assert len(mips) == 6 * 6  # Babylon's loader requires 6 (log2(width) + 1)
    pos = 0
    for e in mips:
        assert e["position"] == pos and d[end + 1 + pos:end + 1 + pos + 8] == b"\x89PNG\r\n\x1a\n"
        pos += e["length"]
    assert end + 1 + pos == len(d)
    assert set(m["irradiance"]) == {"x", "y", "z", "xx", "yy", "zz", "yz", "zx", "xy"}


def test_khronos_set(baked):
    k = baked / "khronos"
    for f in ("ggx/specular.ktx2", "charlie/sheen.ktx2", "lambertian/diffuse.ktx2", "lut_ggx.png", "lut_charlie.png",
              "lut_sheen_E.png"):
        assert (k / f).is_file(), f
    spec = splitsum.load(k / "ggx" / "specular.ktx2", all_levels=True)
    assert [a.shape[1] for a in spec] == [32, 16, 8, 4]  # down to 4 x 4, linear roughness
    # the viewer reads both cubes with one mip count: Charlie at its own size, GGX's level count
    sheen = splitsum.load(k / "charlie" / "sheen.ktx2", all_levels=True)
    assert [a.shape[1] for a in sheen] == [8, 4, 2, 1]
    g = json.loads((k / "ext_lights_image_based" / "ibl.gltf").read_text())
    light = g["extensions"]["EXT_lights_image_based"]["lights"][0]
    assert light["specularImageSize"] == 32 and len(light["specularImages"]) == 2  # 32, 16
    assert len(light["irradianceCoefficients"]) == 9
    for img in g["images"]:
        assert (k / "ext_lights_image_based" / img["uri"]).is_file()


def test_save_gltf_ibl(tmp_path):
    env = splitsum.load("builtin:sky", face_size=32)
    levels = splitsum.prefilter(env, size=32, levels=splitsum.gltf_ibl_levels(32))
    assert len(levels) == 2  # down to 16 x 16
    splitsum.save_gltf_ibl(tmp_path, "probe", levels, splitsum.sh(env))
    g = json.loads((tmp_path / "probe.gltf").read_text())
    assert g["scenes"] == [{"extensions": {"EXT_lights_image_based": {"light": 0}}}]
    assert [len(m) for m in g["extensions"]["EXT_lights_image_based"]["lights"][0]["specularImages"]] == [6, 6]
    assert all((tmp_path / img["uri"]).is_file() for img in g["images"])


def test_khronos_charlie_too_small(cli, tmp_path):
    r = subprocess.run([cli, "bake", "-o", str(tmp_path / "x"), "--size", "64", "--charlie-size", "8", "--lut-size",
                        "16", "--target", "khronos", "--quiet"], capture_output=True, text=True)
    assert r.returncode != 0 and "one mip count" in r.stderr and "use 16 or more" in r.stderr


def test_bad_target_leaves_nothing(cli, tmp_path):
    out = tmp_path / "x"
    r = subprocess.run([cli, "bake", "-o", str(out), "--target", "unity"], capture_output=True, text=True)
    assert r.returncode != 0 and "unity" in r.stderr and not out.exists()
    r = subprocess.run([cli, "bake", "-o", str(out), "--size", "48", "--target", "babylon"], capture_output=True,
                       text=True)
    assert r.returncode != 0 and "power-of-two" in r.stderr and not out.exists()


def test_filament_matches_cmgen(cli, tmp_path):
    """Our KTX against `cmgen --format=ktx --size=64 --deploy` on the same equirect: same header,
    level count and key; the same face orientation (cmgen mirrors its equirect cube, which lands
    on our convention); SH within the two projections' difference."""
    cmgen = shutil.which("cmgen")
    data = os.environ.get("SS_SHARED_DATA", "")
    src = os.path.join(data, STUDIO)
    if not cmgen:
        pytest.skip("cmgen (Debian libfilament-tools) not installed")
    if not os.path.exists(src):
        pytest.skip(f"{src} absent: the cmgen comparison needs ../shared/data")
    run(cmgen, "--format=ktx", "--size=64", f"--deploy={tmp_path}/cm", src)
    theirs = [p for p in (tmp_path / "cm").rglob("*_ibl.ktx")][0]
    run(cli, "bake", src, "-o", tmp_path / "ours", "--size", "64", "--target", "filament", "--quiet")
    ht, kvt, lt = read_ktx1(theirs)
    ho, kvo, lo = read_ktx1(tmp_path / "ours" / "filament" / "filament_ibl.ktx")
    assert ht[:12] == ho[:12] and set(kvt) == set(kvo) == {"sh"}
    mirrored = lo[0][[1, 0, 2, 3, 4, 5]][:, :, ::-1]  # x -> -x
    as_is = np.abs(lt[0] - lo[0]).mean() / lt[0].mean()
    flipped = np.abs(lt[0] - mirrored).mean() / lt[0].mean()
    assert as_is < 0.3 and flipped > 3 * as_is
    sht = np.array([[float(x) for x in l.split()] for l in kvt["sh"].strip().split("\n")])
    sho = np.array([[float(x) for x in l.split()] for l in kvo["sh"].strip().split("\n")])
    assert np.all(np.sign(sht[np.abs(sht) > 0.1]) == np.sign(sho[np.abs(sht) > 0.1]))
    assert abs(sho[0] - sht[0]).max() / sht[0].max() < 0.05
