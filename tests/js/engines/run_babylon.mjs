// node run_babylon.mjs REF.png W COLS EV OUT_DIR ok=file.env mistake=file.env ...
// Renders each .env in Babylon.js and compares it with REF.png's split-sum panel (compare.mjs).
// The case named "ok" (what `splitsum bake --target babylon` wrote) must keep every sphere
// within its tolerance; every other case (make_variants.py: one deliberate mistake each) must
// break at least one. Writes OUT_DIR/babylon.json and OUT_DIR/babylon_<case>.png; exits 77 (skip)
// where Chromium cannot start, 1 on a failed check.
import fs from 'node:fs';
import path from 'node:path';
import {fileURLToPath} from 'node:url';
import {launch, openPage} from './browser.mjs';
import {sphereErrors, summary, tolerance} from './compare.mjs';

const linearToSrgb = (v) => (v <= 0.0031308 ? 12.92 * v : 1.055 * Math.pow(v, 1 / 2.4) - 0.055);
const here = path.dirname(fileURLToPath(import.meta.url));
const [ref, W, COLS, EV, outDir, ...cases] = process.argv.slice(2);
const width = Number(W), cols = Number(COLS), ev = Number(EV);
const {browser, error} = await launch();
if (!browser) { console.log(`babylon: skipped: chromium cannot start: ${error}`); process.exit(77); }
const routes = {'babylon.js': path.join(here, '..', 'node_modules', 'babylonjs', 'babylon.js'),
  'page.js': path.join(here, 'babylon_page.js'), 'ref.png': ref};
for (const c of cases) { const [name, file] = c.split('='); routes[`${name}.env`] = file; }
let failed = 0;
const report = {engine: 'babylon', width, cols, ev, cases: []};
try {
  const page = await openPage(browser, routes, '<html><body><script src="/babylon.js"></script><script src="/page.js"></script></body></html>');
  const refImg = await page.evaluate(() => window.readPng('/ref.png'));
  const panel = (refImg.width - 8) / 3, height = refImg.height;  // split-sum | 4 px | truth | 4 px | difference
  if (panel !== width) throw new Error(`reference panel is ${panel} wide, expected ${width}`);
  const refPanel = new Uint8Array(panel * height * 4);
  for (let y = 0; y < height; y++)
    refPanel.set(refImg.data.slice(y * refImg.width * 4, (y * refImg.width + panel) * 4), y * panel * 4);
  for (const c of cases) {
    const name = c.split('=')[0];
    const t0 = Date.now();
    const px = await page.evaluate((u, w, h, k, e) => window.renderBabylon(u, w, h, k, e), `/${name}.env`, width, height, cols, ev);
    const ms = Date.now() - t0;
    // Babylon's PBR output always goes back to gamma space, pow(1 / 2.2) (applyImageProcessing)
    const errs = sphereErrors(refPanel, px, width, height, cols, ['metal', 'dielectric'], (u) => Math.pow(u, 2.2));
    const over = errs.filter((e) => e.rel_l1 > tolerance(e));
    const ok = name === 'ok' ? over.length === 0 : over.length > 0;
    if (!ok) failed++;
    const s = summary(errs);
    console.log(`babylon ${name.padEnd(9)} ${ms.toString().padStart(5)} ms  mean ${s.mean.toFixed(3)}  max ${s.max.toFixed(3)}  ` +
      errs.map((e) => `${e.material[0]}${e.roughness.toFixed(2)}:${e.rel_l1.toFixed(3)}`).join(' ') +
      `  ${name === 'ok' ? 'within tolerance' : `breaks ${over.length} sphere(s)`}${ok ? '' : '  FAIL'}`);
    report.cases.push({case: name, ms, ...s, pass: ok, spheres: errs});
    const shown = px.map((v, i) => (i % 4 === 3 ? 255 : Math.round(255 * linearToSrgb(Math.pow(v / 255, 2.2)))));
    const b64 = await page.evaluate((p, w, h) => window.pngOf(p, w, h), shown, width, height);
    fs.writeFileSync(path.join(outDir, `babylon_${name}.png`), Buffer.from(b64, 'base64'));
  }
} finally {
  await browser.close();
}
fs.writeFileSync(path.join(outDir, 'babylon.json'), JSON.stringify(report, null, 1));
process.exit(failed ? 1 : 0);
