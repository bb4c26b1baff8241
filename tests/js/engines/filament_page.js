// Runs in the page: Filament (npm `filament`, WebGL) renders the sphere grid lit only by our
// filament_ibl.ktx (its reflections and its "sh" metadata, as Filament's samples load them), the spheres
// a generated glTF drawn with gltfio's ubershaders (the JS build has no other lit material),
// orthographic camera far out on +Z, no post-processing (linear output), exposure 1, the IBL
// scaled by 2^ev. Returns the RGBA8 pixels, rows top to bottom.

// One UV sphere of radius 1 and, per cell, a node + material: a GLB in memory.
function sphereGlb(width, height, cols, kinds) {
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
  const json = {asset: {version: '2.0'}, scene: 0, scenes: [{nodes: nodes.map((_, i) => i)}], nodes, meshes, materials,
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

window.renderFilament = async function (iblUrl, width, height, cols, ev) {
  await new Promise((resolve) => Filament.init([iblUrl], resolve));
  const canvas = document.createElement('canvas');
  canvas.width = width; canvas.height = height;
  document.body.appendChild(canvas);
  const engine = Filament.Engine.create(canvas, {preserveDrawingBuffer: true, antialias: false});
  const scene = engine.createScene();
  // createIblFromKtx1 parses the "sh" key into .shfloats but leaves it to the caller, as
  // Filament's web samples do: reflections + irradianceSh(3, sh)
  const sh = engine.createIblFromKtx1(iblUrl).shfloats;
  const ibl = Filament.IndirectLight.Builder().reflections(engine.createTextureFromKtx1(iblUrl))
    .irradianceSh(3, new Float32Array(sh)).intensity(Math.pow(2, ev)).build(engine);
  scene.setIndirectLight(ibl);
  const loader = engine.createAssetLoader();
  const asset = loader.createAsset(sphereGlb(width, height, cols, ['metal', 'dielectric']));
  await new Promise((resolve) => asset.loadResources(resolve, null, '/', 1));
  scene.addEntities(asset.getEntities());
  const camEntity = Filament.EntityManager.get().create();
  const camera = engine.createCamera(camEntity);
  camera.setProjection(Filament.Camera$Projection.ORTHO, -width / 2, width / 2, -height / 2, height / 2, 1e5 - 200, 1e5 + 200);
  camera.lookAt([0, 0, 1e5], [0, 0, 0], [0, 1, 0]);
  camera.setExposureDirect(1.0);
  const view = engine.createView();
  view.setCamera(camera);
  view.setScene(scene);
  view.setViewport([0, 0, width, height]);
  view.setPostProcessingEnabled(false);
  const renderer = engine.createRenderer();
  renderer.setClearOptions({clearColor: [0, 0, 0, 1], clear: true});
  const swap = engine.createSwapChain();
  for (let i = 0; i < 3; i++) {
    if (renderer.beginFrame(swap)) { renderer.renderView(view); renderer.endFrame(); }
    engine.execute();
    await new Promise((r) => requestAnimationFrame(r));
  }
  const gl = canvas.getContext('webgl2');
  const px = new Uint8Array(width * height * 4);
  gl.readPixels(0, 0, width, height, gl.RGBA, gl.UNSIGNED_BYTE, px);
  const out = new Uint8Array(width * height * 4);
  for (let y = 0; y < height; y++)
    out.set(px.subarray((height - 1 - y) * width * 4, (height - y) * width * 4), y * width * 4);
  return Array.from(out);
};
