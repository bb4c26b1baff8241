#!/usr/bin/env python3
"""Upsamples a Radiance .hdr equirect by an integer factor (bilinear, wrapping in u), for the
size benchmarks of bench/cli_targets.sh when no 2k / 4k map is at hand: the result has no more
detail than its source, only more pixels to load and resample. Writes flat (uncompressed) RGBE.

    bench/upsample_equirect.py IN.hdr FACTOR OUT.hdr
"""
import sys

import numpy as np


def read_hdr(path):
    data = open(path, "rb").read()
    end = data.index(b"\n\n") + 2
    line_end = data.index(b"\n", end)
    dims = data[end:line_end].split()
    if dims[0] != b"-Y" or dims[2] != b"+X":
        raise SystemExit(f"{path}: only -Y H +X W orientation is read")
    h, w = int(dims[1]), int(dims[3])
    pos, out = line_end + 1, np.zeros((h, w, 4), np.uint8)
    for y in range(h):
        if data[pos] != 2 or data[pos + 1] != 2 or (data[pos + 2] << 8 | data[pos + 3]) != w:
            raise SystemExit(f"{path}: only new-style run-length scanlines are read")
        pos += 4
        for c in range(4):
            x = 0
            while x < w:
                n = data[pos]
                if n > 128:
                    out[y, x:x + n - 128, c] = data[pos + 1]
                    x, pos = x + n - 128, pos + 2
                else:
                    out[y, x:x + n, c] = np.frombuffer(data, np.uint8, n, pos + 1)
                    x, pos = x + n, pos + 1 + n
    e = out[..., 3].astype(np.int32)
    scale = np.where(e > 0, np.ldexp(1.0, e - 136), 0.0)  # (m + 0.5) 2^(e - 136), Radiance's decode
    return (out[..., :3] + 0.5) * scale[..., None] * (e[..., None] > 0)


def write_hdr(path, img):
    h, w, _ = img.shape
    m = img.max(axis=2)
    mant, e = np.frexp(m)
    rgbe = np.zeros((h, w, 4), np.uint8)
    ok = m > 1e-32
    scale = np.where(ok, mant * 256.0 / np.where(ok, m, 1.0), 0.0)
    rgbe[..., :3] = np.clip(img * scale[..., None], 0, 255).astype(np.uint8)
    rgbe[..., 3] = np.where(ok, e + 128, 0).astype(np.uint8)
    with open(path, "wb") as f:
        f.write(b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n" + f"-Y {h} +X {w}\n".encode() + rgbe.tobytes())


def upsample(img, k):
    h, w, _ = img.shape
    # output pixel centres in input pixel units
    ys = (np.arange(h * k) + 0.5) / k - 0.5
    xs = (np.arange(w * k) + 0.5) / k - 0.5
    y0 = np.clip(np.floor(ys).astype(int), 0, h - 1)
    y1 = np.clip(y0 + 1, 0, h - 1)
    fy = np.clip(ys - np.floor(ys), 0, 1)[:, None, None]
    x0 = np.floor(xs).astype(int) % w
    x1 = (x0 + 1) % w
    fx = (xs - np.floor(xs))[None, :, None]
    rows = img[y0] * (1 - fy) + img[y1] * fy
    return rows[:, x0] * (1 - fx) + rows[:, x1] * fx


if __name__ == "__main__":
    if len(sys.argv) != 4:
        raise SystemExit(__doc__)
    write_hdr(sys.argv[3], upsample(read_hdr(sys.argv[1]), int(sys.argv[2])))
