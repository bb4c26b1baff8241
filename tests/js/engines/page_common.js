// Helpers every engine page shares.

// The reference PNG's bytes, undecorated (no colour management, no premultiplication).
window.readPng = async function (url) {
  const blob = await (await fetch(url)).blob();
  const bmp = await createImageBitmap(blob, {colorSpaceConversion: 'none', premultiplyAlpha: 'none'});
  const c = new OffscreenCanvas(bmp.width, bmp.height);
  const g = c.getContext('2d');
  g.drawImage(bmp, 0, 0);
  return {width: bmp.width, height: bmp.height, data: Array.from(g.getImageData(0, 0, bmp.width, bmp.height).data)};
};

// RGBA8 pixels (rows top to bottom) as a PNG data URL, for the comparison figures.
window.pngOf = async function (pixels, width, height) {
  const c = new OffscreenCanvas(width, height);
  c.getContext('2d').putImageData(new ImageData(new Uint8ClampedArray(pixels), width, height), 0, 0);
  const blob = await c.convertToBlob({type: 'image/png'});
  const buf = new Uint8Array(await blob.arrayBuffer());
  let s = '';
  for (let i = 0; i < buf.length; i++) s += String.fromCharCode(buf[i]);
  return btoa(s);
};

// One UV sphere of radius 1 and, per cell, a node + material: a GLB in memory (Filament and the
// Khronos viewer draw it). With `camera`, also an orthographic glTF camera far out on +Z looking
// along -Z that frames the width x height panel (engines take v from the eye even in orthographic
// projection, and the panel has v = +Z at every pixel).
function sphereGlb(width, height, cols, kinds, camera = false) {
  const seg = 64, ring = 32, pos = [], nrm = [], idx = [];
  for (let j = 0; j <= ring; j++) {
    const th = Math.PI * j / ring;
    for (let i = 0; i <= seg; i++) {
      const ph = 2 * Math.PI * i / seg;
      const p = [Math.sin(th) * Math.cos(ph), Math.cos(th), Math.sin(th) * Math.sin(ph)];
      pos.push(...p); nrm.push(...p);
    }
  }
  for (let j = 0; j < ring; j++)
    for (let i = 0; i < seg; i++) {
      const a = j * (seg + 1) + i, b = a + seg + 1;
      idx.push(a, a + 1, b, a + 1, b + 1, b);
    }
  const P = new Float32Array(pos), Nn = new Float32Array(nrm), I = new Uint16Array(idx);
  const bin = new Uint8Array(P.byteLength + Nn.byteLength + I.byteLength + 2);
  bin.set(new Uint8Array(P.buffer), 0); bin.set(new Uint8Array(Nn.buffer), P.byteLength);
  bin.set(new Uint8Array(I.buffer), P.byteLength + Nn.byteLength);
  const cell = width / cols, rows = height / cell, nodes = [], materials = [], meshes = [];
  for (let row = 0; row < rows; row++)
    for (let col = 0; col < cols; col++) {
      const k = materials.length, metal = kinds[row] === 'metal';
      materials.push({pbrMetallicRoughness: {
        baseColorFactor: metal ? [1.0, 0.78, 0.34, 1] : [0.75, 0.25, 0.20, 1],
        metallicFactor: metal ? 1 : 0, roughnessFactor: col / (cols - 1)}});
      meshes.push({primitives: [{attributes: {POSITION: 0, NORMAL: 1}, indices: 2, material: k}]});
      const r = 0.45 * cell;
      nodes.push({mesh: k, translation: [(col + 0.5) * cell - width / 2, height / 2 - (row + 0.5) * cell, 0], scale: [r, r, r]});
    }
  const cameras = [];
  if (camera) {
    cameras.push({type: 'orthographic', orthographic: {xmag: width / 2, ymag: height / 2, znear: 1e5 - 200, zfar: 1e5 + 200}});
    nodes.push({camera: 0, translation: [0, 0, 1e5]});
  }
  const json = {asset: {version: '2.0'}, scene: 0, scenes: [{nodes: nodes.map((_, i) => i)}], nodes, meshes, materials,
    ...(camera ? {cameras} : {}),
    buffers: [{byteLength: bin.byteLength}],
    bufferViews: [{buffer: 0, byteOffset: 0, byteLength: P.byteLength, target: 34962},
      {buffer: 0, byteOffset: P.byteLength, byteLength: Nn.byteLength, target: 34962},
      {buffer: 0, byteOffset: P.byteLength + Nn.byteLength, byteLength: I.byteLength, target: 34963}],
    accessors: [{bufferView: 0, componentType: 5126, count: P.length / 3, type: 'VEC3', min: [-1, -1, -1], max: [1, 1, 1]},
      {bufferView: 1, componentType: 5126, count: Nn.length / 3, type: 'VEC3'},
      {bufferView: 2, componentType: 5123, count: I.length, type: 'SCALAR'}]};
  let js = new TextEncoder().encode(JSON.stringify(json));
  const jpad = (4 - js.length % 4) % 4, bpad = (4 - bin.length % 4) % 4;
  const total = 12 + 8 + js.length + jpad + 8 + bin.length + bpad;
  const out = new Uint8Array(total), dv = new DataView(out.buffer);
  dv.setUint32(0, 0x46546C67, true); dv.setUint32(4, 2, true); dv.setUint32(8, total, true);
  dv.setUint32(12, js.length + jpad, true); dv.setUint32(16, 0x4E4F534A, true);
  out.set(js, 20); for (let i = 0; i < jpad; i++) out[20 + js.length + i] = 0x20;
  let o = 20 + js.length + jpad;
  dv.setUint32(o, bin.length + bpad, true); dv.setUint32(o + 4, 0x004E4942, true);
  out.set(bin, o + 8);
  return out;
}
