// Runs in the page (an ES module): the Khronos glTF Sample Viewer's engine (npm
// @khronosgroup/gltf-viewer, the renderer of the glTF Sample Viewer) renders the sphere grid lit
// only by our khronos/ set: ggx/specular.ktx2, lambertian/diffuse.ktx2, charlie/sheen.ktx2 and
// the three LUT PNGs. Orthographic glTF camera far out on +Z, tone mapping off, exposure 2^ev;
// the viewer writes pow(linear, 1 / 2.2). Returns the RGBA8 pixels, rows top to bottom.
//
// The viewer's only public environment path, ResourceLoader.loadEnvironment(hdr, luts), takes a
// panorama and filters it on the GPU itself (_loadEnvironmentFromPanorama in
// dist/gltf-viewer.module.js). What it returns is a glTF-like object whose images are WebGL
// textures (ImageMimeType.GLTEXTURE: gltfWebGl.setTexture binds image.image as it is) plus
// mipCount and iblIntensityScale; the renderer reads nothing else (applyEnvironmentMap). So the
// page asks it for that object and puts our files behind it: the cubes decoded by the viewer's own
// KTX2 loader (its libktx build, KtxDecoder.loadKtxFromBuffer), the LUTs loaded and uploaded by its own
// PNG path. Its filtering is skipped: at its fixed 256 per face and 1024 samples it takes 138 s
// under SwiftShader, and its result is replaced anyway.
import {GltfView, GltfState} from '/engine.js';

let viewer = null;  // one WebGL context, view and state for every case of the page

// An 8 x 4 Radiance HDR for loadEnvironment's panorama (flat RGBE rows).
function tinyHdr() {
  const head = new TextEncoder().encode('#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 4 +X 8\n');
  const out = new Uint8Array(head.length + 8 * 4 * 4);
  out.set(head);
  out.fill(128, head.length);
  return out.buffer;
}

async function start(width, height, cols) {
  const canvas = document.createElement('canvas');
  canvas.width = width; canvas.height = height;
  document.body.appendChild(canvas);
  const gl = canvas.getContext('webgl2', {preserveDrawingBuffer: true, antialias: false});
  const view = new GltfView(gl);
  const state = view.createState();
  // no Draco in our glTF: a stand-in module instead of the decoder the viewer would fetch
  const loader = view.createResourceLoader((m) => m.onModuleLoaded({}), undefined, '/libs/');
  state.gltf = await loader.loadGltf(sphereGlb(width, height, cols, ['metal', 'dielectric'], true).buffer);
  state.sceneIndex = 0;
  state.cameraIndex = 0;
  const p = state.renderingParameters;
  p.toneMap = GltfState.ToneMaps.NONE;  // linear, clamped at 1, then pow(1 / 2.2)
  p.usePunctual = false;
  p.renderEnvironmentMap = false;
  p.clearColor = [0, 0, 0, 255];
  p.iblIntensity = 1;
  // The viewer's panorama-to-cube pass puts the panorama's centre column on +X (dirToUV:
  // u = 0.5 + atan(z, x) / 2 pi) and its default rotation of 90 degrees about +Y turns that to
  // +Z, the viewer's "front". Our cubes are already in the glTF frame (KTX2 faces +X -X +Y -Y +Z
  // -Z, "rd": the cube-map convention the shader samples): no rotation.
  p.environmentRotation = 0;
  viewer = {gl, view, state, loader};
}

// The viewer's environment object, its own GPU filtering skipped (all of it is drawArrays of a
// fullscreen triangle into its cubes and LUTs).
async function viewerEnvironment(sheenELut) {
  const {gl, loader} = viewer;
  const draw = gl.drawArrays;
  gl.drawArrays = () => {};
  try {
    return await loader.loadEnvironment(tinyHdr(), {lut_sheen_E_file: sheenELut});
  } finally {
    gl.drawArrays = draw;
  }
}

// A cube of ours behind env's texture `info`, decoded and uploaded by the viewer's KTX2 loader
// with every stored level; sampled as the viewer's own cubes are (trilinear, clamped), down to our
// last level (our chains stop at 4 x 4, so the texture is mip-complete only with MAX_LEVEL set).
async function useCube(env, info, url) {
  const {gl, view} = viewer;
  const tex = env.textures[info.index], img = env.images[tex.source];
  const bytes = new Uint8Array(await (await fetch(url)).arrayBuffer());
  const levels = Math.max(1, new DataView(bytes.buffer).getUint32(40, true));  // KTX2 levelCount
  const cube = await view.ktxDecoder.loadKtxFromBuffer(bytes);
  if (!cube) throw new Error(`${url}: the viewer's KTX2 loader refused it`);
  gl.bindTexture(gl.TEXTURE_CUBE_MAP, cube);
  gl.texParameteri(gl.TEXTURE_CUBE_MAP, gl.TEXTURE_MIN_FILTER, levels > 1 ? gl.LINEAR_MIPMAP_LINEAR : gl.LINEAR);
  gl.texParameteri(gl.TEXTURE_CUBE_MAP, gl.TEXTURE_MAG_FILTER, gl.LINEAR);
  gl.texParameteri(gl.TEXTURE_CUBE_MAP, gl.TEXTURE_WRAP_S, gl.CLAMP_TO_EDGE);
  gl.texParameteri(gl.TEXTURE_CUBE_MAP, gl.TEXTURE_WRAP_T, gl.CLAMP_TO_EDGE);
  gl.texParameteri(gl.TEXTURE_CUBE_MAP, gl.TEXTURE_MAX_LEVEL, levels - 1);
  gl.deleteTexture(img.image);
  img.image = cube;
  tex.glTexture = undefined;  // setTexture takes image.image on first use
  return levels;
}

// A LUT PNG of ours behind env's texture `info`: loaded by the viewer's image loader and
// uploaded by its PNG path on first use (RGBA8, linear, no flip: the file's first row is
// texture coordinate 0).
async function useLut(env, info, url) {
  const {gl} = viewer;
  const tex = env.textures[info.index], img = env.images[tex.source];
  if (img.mimeType === 'image/texture') gl.deleteTexture(img.image);
  img.image = undefined; img.uri = url; img.mimeType = 'image/png';
  await img.load(env);
  if (!img.image) throw new Error(`${url}: the viewer could not load it`);
  tex.glTexture = undefined;
  tex.initialized = false;
}

window.renderKhronos = async function (setUrl, width, height, cols, ev) {
  if (!viewer) await start(width, height, cols);
  const {gl, view, state} = viewer;
  const env = await viewerEnvironment(`${setUrl}/lut_sheen_E.png`);
  const levels = await useCube(env, env.specularEnvMap, `${setUrl}/ggx/specular.ktx2`);
  const sheenLevels = await useCube(env, env.sheenEnvMap, `${setUrl}/charlie/sheen.ktx2`);
  await useCube(env, env.diffuseEnvMap, `${setUrl}/lambertian/diffuse.ktx2`);
  await useLut(env, env.lut, `${setUrl}/lut_ggx.png`);
  await useLut(env, env.sheenLUT, `${setUrl}/lut_charlie.png`);
  // loadEnvironment loads lut_sheen_E.png but marks its texture initialized, so version 1.1.0
  // never uploads it (an empty texture: E = 0, no sheen albedo scaling); ours goes through the
  // viewer's PNG upload like the other tables
  const sheenE = env.textures[env.sheenELUT.index];
  if (!env.images[sheenE.source].image) throw new Error(`${setUrl}/lut_sheen_E.png: the viewer could not load it`);
  sheenE.initialized = false;
  if (sheenLevels !== levels) throw new Error('ggx and charlie cubes differ in level count (the viewer has one u_MipCount)');
  // the viewer samples lod = roughness (u_MipCount - 1) over the levels we stored; no HDR rescale
  env.mipCount = levels;
  env.iblIntensityScale = 1;
  state.environment = env;
  state.renderingParameters.exposure = Math.pow(2, ev);
  view.renderFrame(state, width, height);
  const px = new Uint8Array(width * height * 4);
  gl.readPixels(0, 0, width, height, gl.RGBA, gl.UNSIGNED_BYTE, px);
  const out = new Uint8Array(width * height * 4);
  for (let y = 0; y < height; y++)  // GL rows are bottom to top
    out.set(px.subarray((height - 1 - y) * width * 4, (height - y) * width * 4), y * width * 4);
  return Array.from(out);
};
