// node run_engine.mjs ENGINE REF.png W COLS EV OUT_DIR ok=FILE mistake=FILE ...
// Renders each file in the engine (babylon: a .env; babylon_gltf: a folder with our
// EXT_lights_image_based glTF; filament: an IBL .ktx; khronos: the folder of the sample viewer's
// set) and compares it with REF.png's split-sum panel (compare.mjs). The case named "ok" (what
// `splitsum bake --target` wrote) must keep every sphere within its tolerance; every other case
// (make_variants.py: one deliberate mistake each) must break at least one. Writes
// OUT_DIR/<engine>.json and OUT_DIR/<engine>_<case>.png; exits 77 (skip) where Chromium cannot
// start, 1 on a failed check.
import fs from 'node:fs';
import path from 'node:path';
import {fileURLToPath} from 'node:url';
import {launch, openPage} from './browser.mjs';
import {sphereErrors, summary, tolerance} from './compare.mjs';

const linearToSrgb = (v) => (v <= 0.0031308 ? 12.92 * v : 1.055 * Math.pow(v, 1 / 2.4) - 0.055);
const here = path.dirname(fileURLToPath(import.meta.url));
const [engineName, ref, W, COLS, EV, outDir, ...cases] = process.argv.slice(2);
// Per engine: its script (`lib`, served as /engine.js), the classic scripts the page loads in
// order (`scripts`; `module`: the page imports /engine.js as an ES module instead), the page's
// entry point, the file extension ('' for a folder: the Khronos viewer's set, a glTF with its
// images), and how its output bytes decode to linear (Babylon's PBR output always goes back to
// gamma space, pow(1 / 2.2), in applyImageProcessing; Filament without post-processing writes
// linear values; the Khronos viewer without tone mapping writes pow(linear, 1 / 2.2),
// tonemapping.glsl linearTosRGB).
const nm = path.join(here, '..', 'node_modules'), viewer = path.join(nm, '@khronosgroup', 'gltf-viewer', 'dist');
const gamma = (u) => Math.pow(u, 2.2);
const ENGINES = {
  babylon: {lib: path.join(nm, 'babylonjs', 'babylon.js'), scripts: ['engine.js'], page: 'babylon_page.js',
    render: 'renderBabylon', ext: 'env', decode: gamma},
  // EXT_lights_image_based through Babylon's glTF loader (the same page and scene)
  babylon_gltf: {lib: path.join(nm, 'babylonjs', 'babylon.js'), scripts: ['engine.js', 'loaders.js'],
    page: 'babylon_page.js', render: 'renderBabylonGltf', ext: '', decode: gamma,
    extra: {'loaders.js': path.join(nm, 'babylonjs-loaders', 'babylonjs.loaders.js')}},
  filament: {lib: path.join(nm, 'filament', 'filament.js'), scripts: ['engine.js'], page: 'filament_page.js',
    render: 'renderFilament', ext: 'ktx', decode: (u) => u, pagePerCase: true,  // one Filament module per page
    extra: {'filament.wasm': path.join(nm, 'filament', 'filament.wasm')}},
  khronos: {lib: path.join(viewer, 'gltf-viewer.module.js'), scripts: ['libs/libktx.js'], module: true,
    page: 'khronos_page.js', render: 'renderKhronos', ext: '', decode: gamma,
    extra: Object.fromEntries(['libktx.js', 'libktx.wasm', 'mikktspace_bg.wasm'].map((f) => [`libs/${f}`, path.join(viewer, 'libs', f)]))},
};
const eng = ENGINES[engineName];
const width = Number(W), cols = Number(COLS), ev = Number(EV);
const {browser, error} = await launch();
if (!browser) { console.log(`${engineName}: skipped: chromium cannot start: ${error}`); process.exit(77); }
const routes = {'engine.js': eng.lib, 'common.js': path.join(here, 'page_common.js'), 'page.js': path.join(here, eng.page),
  'ref.png': ref, ...(eng.extra || {})};
const caseUrl = (name) => (eng.ext ? `/${name}.${eng.ext}` : `/${name}`);
for (const c of cases) { const [name, file] = c.split('='); routes[caseUrl(name).slice(1) + (eng.ext ? '' : '/')] = file; }
let failed = 0;
const report = {engine: engineName, width, cols, ev, cases: []};
try {
  const html = '<html><body>' + eng.scripts.map((f) => `<script src="/${f}"></script>`).join('') +
    `<script src="/common.js"></script><script ${eng.module ? 'type="module" ' : ''}src="/page.js"></script></body></html>`;
  let page = await openPage(browser, routes, html);
  const refImg = await page.evaluate(() => window.readPng('/ref.png'));
  const panel = (refImg.width - 8) / 3, height = refImg.height;  // split-sum | 4 px | truth | 4 px | difference
  if (panel !== width) throw new Error(`reference panel is ${panel} wide, expected ${width}`);
  const refPanel = new Uint8Array(panel * height * 4);
  for (let y = 0; y < height; y++)
    refPanel.set(refImg.data.slice(y * refImg.width * 4, (y * refImg.width + panel) * 4), y * panel * 4);
  for (const [i, c] of cases.entries()) {
    const name = c.split('=')[0];
    const t0 = Date.now();
    if (eng.pagePerCase && i > 0) {
      await page.close();
      page = await openPage(browser, routes, html);
    }
    const px = await page.evaluate((f, u, w, h, k, e) => window[f](u, w, h, k, e), eng.render, caseUrl(name),
      width, height, cols, ev);
    const ms = Date.now() - t0;
    const errs = sphereErrors(refPanel, px, width, height, cols, ['metal', 'dielectric'], eng.decode);
    const over = errs.filter((e) => e.rel_l1 > tolerance(engineName, e));
    const ok = name === 'ok' ? over.length === 0 : over.length > 0;
    if (!ok) failed++;
    const s = summary(errs);
    console.log(`${engineName} ${name.padEnd(9)} ${ms.toString().padStart(5)} ms  mean ${s.mean.toFixed(3)}  max ${s.max.toFixed(3)}  ` +
      errs.map((e) => `${e.material[0]}${e.roughness.toFixed(2)}:${e.rel_l1.toFixed(3)}`).join(' ') +
      `  ${name === 'ok' ? 'within tolerance' : `breaks ${over.length} sphere(s)`}${ok ? '' : '  FAIL'}`);
    report.cases.push({case: name, ms, ...s, pass: ok, spheres: errs});
    const shown = px.map((v, i) => (i % 4 === 3 ? 255 : Math.round(255 * linearToSrgb(eng.decode(v / 255)))));
    const b64 = await page.evaluate((p, w, h) => window.pngOf(p, w, h), shown, width, height);
    fs.writeFileSync(path.join(outDir, `${engineName}_${name}.png`), Buffer.from(b64, 'base64'));
  }
} finally {
  await browser.close();
}
fs.writeFileSync(path.join(outDir, `${engineName}.json`), JSON.stringify(report, null, 1));
process.exit(failed ? 1 : 0);
