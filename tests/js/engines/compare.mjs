// The comparison with `splitsum render`'s split-sum panel: both images in linear RGB (the
// reference was rendered with --tonemap clamp, so it decodes exactly through the sRGB curve; an
// engine's bytes decode through its own output curve, `decode`), spheres laid out as src/render/render.c lays them (cell = W /
// cols, radius 0.9 of the half cell, orthographic view along -Z). Per sphere, the relative L1
// error of the luminance over its interior (r < 0.85 R: the silhouette is where the engines'
// horizon handling and antialiasing differ), skipping pixels saturated in either image.
export const RADIUS = 0.9;
const srgbToLinear = (u) => (u <= 0.04045 ? u / 12.92 : Math.pow((u + 0.055) / 1.055, 2.4));
const lum = (r, g, b) => 0.2126 * r + 0.7152 * g + 0.0722 * b;

export function sphereErrors(ref, eng, width, height, cols, rowNames, decode) {
  const cell = width / cols, out = [];
  for (let row = 0; row < height / cell; row++) {
    for (let col = 0; col < cols; col++) {
      let sa = 0, sr = 0, se = 0, n = 0;
      for (let y = row * cell; y < (row + 1) * cell; y++) {
        for (let x = col * cell; x < (col + 1) * cell; x++) {
          const cx = ((x % cell) + 0.5) / cell * 2 - 1, cy = ((y % cell) + 0.5) / cell * 2 - 1;
          if (Math.hypot(cx, cy) / RADIUS >= 0.85) continue;
          const i = (y * width + x) * 4;
          const r = [0, 1, 2].map((c) => srgbToLinear(ref[i + c] / 255));
          const e = [0, 1, 2].map((c) => decode(eng[i + c] / 255));
          if (Math.max(...r) >= 0.99 || Math.max(...e) >= 0.99) continue;
          sa += Math.abs(lum(...e) - lum(...r));
          sr += lum(...r);
          se += lum(...e);
          n++;
        }
      }
      out.push({material: rowNames[row], roughness: col / (cols - 1), pixels: n, rel_l1: sr > 0 ? sa / sr : 0, ratio: sr > 0 ? se / sr : 0});
    }
  }
  return out;
}

export function summary(errs) {
  const v = errs.filter((e) => e.pixels > 0).map((e) => e.rel_l1);
  return {mean: v.reduce((a, b) => a + b, 0) / v.length, max: Math.max(...v)};
}

// Per-sphere tolerance on rel_l1, from each engine's measured floor against the panel
// (docs/engines.md), tight enough that every deliberate mistake breaks at least one sphere.
//   babylon: the mirror differs only by 8-bit output and RGBD; the r = 1 metal by where Babylon's
//            lod falls between the 4 x 4 and 2 x 2 levels; the rest by its BRDF details.
//   filament: its BRDF is not the panel's for metals: roughness is clamped to >= 0.045, whose lod
//            0.18 mixes in level 1 (the mirror's sun becomes a glow), and multiple-scattering
//            energy compensation 1 + f0 (1 / E - 1) brightens rough gold up to 3.3x at r = 1
//            (E = A + B = 1 - ln 2 there); dielectrics (f0 = 0.04) are close.
//   babylon_gltf: as babylon, but Babylon's loader reads the extension's levels at
//            lod = (L - 1) log2(size r^2) / log2(size), not the spec's even spacing in roughness:
//            r = 1/3 reads the level of r ~ 0.47, r = 2/3 that of r ~ 0.8.
//   khronos: the mirror differs by 8-bit output alone; r = 1/3 falls between two of our levels
//            (lod 4/3) where the panel has one; rough metals are brightened by the viewer's
//            multiple-scattering term (Fdez-Aguera 2019: 1.29x at r = 2/3, 2.2x at r = 1, as
//            predicted from our DFG table); dielectrics weight their diffuse by 1 - F.
const TOLERANCE = {
  babylon: {metal: [0.015, 0.10, 0.10, 0.30], dielectric: [0.10, 0.10, 0.10, 0.10]},
  filament: {metal: [0.40, 0.15, 0.45, 3.0], dielectric: [0.10, 0.10, 0.10, 0.10]},
  babylon_gltf: {metal: [0.015, 0.40, 0.13, 0.30], dielectric: [0.08, 0.08, 0.08, 0.08]},
  khronos: {metal: [0.02, 0.12, 0.35, 1.5], dielectric: [0.08, 0.08, 0.08, 0.08]},
};
export function tolerance(engine, e) {
  const t = TOLERANCE[engine][e.material];
  return t[Math.round(e.roughness * (t.length - 1))];
}
