// Runs in the page: Babylon.js renders the sphere grid lit only by our environment, orthographic
// camera at +Z looking along -Z, image processing off (linear output), the environment scaled by
// 2^ev. Returns the RGBA8 pixels, rows top to bottom. Two sources:
//   renderBabylon      an .env (our babylon target, CubeTexture.CreateFromPrefilteredData) in a
//                      right-handed scene (the library's and glTF's frame)
//   renderBabylonGltf  our glTF EXT_lights_image_based file through Babylon's own glTF loader
//                      (npm babylonjs-loaders: the scene's light becomes scene.environmentTexture)
//                      in the loader's default left-handed scene, where it maps glTF by x -> -x,
//                      so the spheres go to -x as it would put them (the grid reads the same on
//                      screen: the camera's right is -x there).
// leftHanded: the latter's frame.
async function renderBabylonWith(loadEnvironment, width, height, cols, ev, leftHanded) {
  const canvas = document.createElement('canvas');
  canvas.width = width; canvas.height = height;
  document.body.appendChild(canvas);
  const engine = new BABYLON.Engine(canvas, false, {preserveDrawingBuffer: true, antialias: false});
  engine.setHardwareScalingLevel(1);
  const scene = new BABYLON.Scene(engine);
  scene.useRightHandedSystem = !leftHanded;
  scene.clearColor = new BABYLON.Color4(0, 0, 0, 1);
  scene.imageProcessingConfiguration.isEnabled = false;
  await loadEnvironment(scene);
  scene.environmentIntensity = Math.pow(2, ev);
  // far away: Babylon takes v from the eye position even for an orthographic camera, and the
  // panel has v = +Z at every pixel
  const cam = new BABYLON.FreeCamera('cam', new BABYLON.Vector3(0, 0, 1e5), scene);
  cam.setTarget(BABYLON.Vector3.Zero());
  cam.mode = BABYLON.Camera.ORTHOGRAPHIC_CAMERA;
  cam.orthoLeft = -width / 2; cam.orthoRight = width / 2;
  cam.orthoTop = height / 2; cam.orthoBottom = -height / 2;
  cam.minZ = 1e5 - 200; cam.maxZ = 1e5 + 200;
  const cell = width / cols, rows = height / cell;
  const kinds = ['metal', 'dielectric'];
  for (let row = 0; row < rows; row++) {
    for (let col = 0; col < cols; col++) {
      const s = BABYLON.MeshBuilder.CreateSphere(`s${row}_${col}`, {diameter: 0.9 * cell, segments: 96}, scene);
      s.position.x = ((col + 0.5) * cell - width / 2) * (leftHanded ? -1 : 1);
      s.position.y = height / 2 - (row + 0.5) * cell;
      const m = new BABYLON.PBRMaterial(`m${row}_${col}`, scene);
      m.roughness = col / (cols - 1);
      if (kinds[row] === 'metal') {  // src/render: f0 = (1.00, 0.78, 0.34), f90 = 1
        m.metallic = 1; m.albedoColor = new BABYLON.Color3(1.0, 0.78, 0.34);
      } else {                          // albedo (0.75, 0.25, 0.20), f0 = 0.04
        m.metallic = 0; m.albedoColor = new BABYLON.Color3(0.75, 0.25, 0.20);
      }
      m.useRadianceOcclusion = false;
      m.useHorizonOcclusion = false;
      // the split-sum panel's model: single scattering, Lambert diffuse, the LD cube as it is (Babylon
      // 9 defaults to energy compensation, Oren-Nayar diffuse and mixing the irradiance into rough
      // radiance, mix(radiance, irradiance, alphaG))
      m.brdf.useEnergyConservation = false;
      m.brdf.mixIblRadianceWithIrradiance = false;
      m.brdf.baseDiffuseModel = BABYLON.Constants.MATERIAL_DIFFUSE_MODEL_LAMBERT;
      s.material = m;
    }
  }
  await new Promise((resolve, reject) => {
    const t = setTimeout(() => reject(new Error('the environment did not load')), 20000);
    scene.executeWhenReady(() => { clearTimeout(t); resolve(); });
  });
  scene.render();
  scene.render();
  const px = await engine.readPixels(0, 0, width, height);
  const out = new Uint8Array(width * height * 4);
  for (let y = 0; y < height; y++)  // GL rows are bottom to top
    out.set(px.subarray((height - 1 - y) * width * 4, (height - y) * width * 4), y * width * 4);
  engine.dispose();
  canvas.remove();
  return Array.from(out);
}

window.renderBabylon = (envUrl, width, height, cols, ev) => renderBabylonWith((scene) => {
  scene.environmentTexture = BABYLON.CubeTexture.CreateFromPrefilteredData(envUrl, scene);
}, width, height, cols, ev, false);

// gltfUrl: a folder holding ibl.gltf and its face PNGs
window.renderBabylonGltf = (gltfUrl, width, height, cols, ev) => renderBabylonWith(async (scene) => {
  await BABYLON.AppendSceneAsync(`${gltfUrl}/ibl.gltf`, scene);
  const env = scene.environmentTexture;
  if (!env) throw new Error('the glTF loader set no environment from EXT_lights_image_based');
  // The loader decodes the RGBD faces to linear half floats (RawCubeTexture.updateRGBDAsync, as
  // for an .env) but leaves the texture's gammaSpace at its default, true, so the PBR shader
  // decodes it once more (GAMMAREFLECTION, pow 2.2); Babylon's .env path sets it false
  // (CubeTexture for ".env" URLs). Measured in 9.28: docs/engines.md.
  if (env.gammaSpace && !window.ssKeepLoaderGamma) env.gammaSpace = false;
}, width, height, cols, ev, true);
