// Runs in the page: Filament (npm `filament`, WebGL) renders the sphere grid lit only by our
// filament_ibl.ktx (its reflections and its "sh" metadata, as Filament's samples load them), the spheres
// a generated glTF drawn with gltfio's ubershaders (the JS build has no other lit material),
// orthographic camera far out on +Z, no post-processing (linear output), exposure 1, the IBL
// scaled by 2^ev. Returns the RGBA8 pixels, rows top to bottom.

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
