// Headless Chromium (Debian's /usr/bin/chromium, WebGL through SwiftShader) serving local files
// to a page at http://ss.test/ through request interception: nothing is fetched from a network.
import fs from 'node:fs';
import path from 'node:path';
import puppeteer from 'puppeteer-core';

const TYPES = {'.js': 'text/javascript', '.mjs': 'text/javascript', '.html': 'text/html', '.png': 'image/png',
  '.wasm': 'application/wasm', '.json': 'application/json', '.env': 'application/octet-stream',
  '.ktx': 'application/octet-stream', '.ktx2': 'application/octet-stream', '.gltf': 'model/gltf+json'};

export const CHROMIUM = process.env.SS_CHROMIUM || '/usr/bin/chromium';

// Starts the browser; returns null (the caller skips) where it cannot start.
export async function launch() {
  if (!fs.existsSync(CHROMIUM)) return {error: `${CHROMIUM} not found`};
  try {
    const browser = await puppeteer.launch({executablePath: CHROMIUM, headless: true, timeout: 30000,
      args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--ignore-gpu-blocklist',
        '--disable-gpu-driver-bug-workarounds']});
    return {browser};
  } catch (e) {
    return {error: String(e.message || e).split('\n')[0]};
  }
}

// A page whose http://ss.test/<name> requests are answered from routes[name] (a file path),
// routes['<dir>/'] + the rest for a name under <dir>/ (a folder), or routes['*'] + name.
export async function openPage(browser, routes, html) {
  const page = await browser.newPage();
  page.on('console', (m) => { if (process.env.SS_JS_VERBOSE) console.error('page:', m.text()); });
  page.on('pageerror', (e) => console.error('page error:', e.message));
  await page.setRequestInterception(true);
  page.on('request', (req) => {
    const url = new URL(req.url());
    if (url.host !== 'ss.test') return req.abort();
    const name = decodeURIComponent(url.pathname.slice(1));
    if (name === '') return req.respond({status: 200, contentType: 'text/html', body: html});
    let file = routes[name];
    const slash = name.indexOf('/');  // routes['dir/']: a folder served under /dir/
    if (!file && slash > 0 && routes[name.slice(0, slash + 1)] && !name.includes('..'))
      file = path.join(routes[name.slice(0, slash + 1)], name.slice(slash + 1));
    if (!file && routes['*'] && !name.includes('..')) file = path.join(routes['*'], name);
    if (!file || !fs.existsSync(file)) {
      if (process.env.SS_JS_VERBOSE) console.error('404:', name);
      return req.respond({status: 404, body: 'not found'});
    }
    req.respond({status: 200, contentType: TYPES[path.extname(file)] || 'application/octet-stream',
      body: fs.readFileSync(file)});
  });
  await page.goto('http://ss.test/', {waitUntil: 'load'});
  return page;
}
