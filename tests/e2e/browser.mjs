// Shared by the e2e tests and the benchmark: a static server for the built site and a headless
// Chromium (Debian's /usr/bin/chromium, driven by playwright-core, which downloads no browser).
import fs from 'node:fs';
import http from 'node:http';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { after, before } from 'node:test';
import { chromium } from 'playwright-core';

const here = path.dirname(fileURLToPath(import.meta.url));

/** The built site (`cargo xtask build-web`), or REACHLAB_SITE_DIR. */
export const siteDir = process.env.REACHLAB_SITE_DIR ?? path.resolve(here, '../../web/dist');

/** Where tests write screenshots. */
export const artifactsDir = path.join(here, 'artifacts');

/** Flags for every run (see ../../../shared/toolchain.md, "Browsers, headless, no GPU"). */
const BASE_FLAGS = [
  '--headless',
  '--no-sandbox',
  '--disable-quic',
  '--no-first-run',
  '--disable-background-networking',
  '--disable-component-update',
  '--disable-sync',
  '--enable-unsafe-swiftshader',
];

/**
 * Extra flags per backend. WebGL2 needs none (ANGLE on SwiftShader). WebGPU needs the whole
 * set: with `--enable-unsafe-webgpu` alone an adapter appears but the canvas stays blank.
 */
export const BACKEND_FLAGS = {
  webgl2: [],
  webgpu: [
    '--enable-unsafe-webgpu',
    '--enable-features=Vulkan',
    '--use-angle=swiftshader',
    '--use-vulkan=swiftshader',
  ],
};

/** Launches Chromium with the flags for `backend` ("webgl2" or "webgpu"). */
export async function launch(backend) {
  const flags = BACKEND_FLAGS[backend];
  if (!flags) throw new Error(`unknown backend ${backend}: use webgl2 or webgpu`);
  // playwright gives every launch a fresh, temporary --user-data-dir.
  return chromium.launch({
    executablePath: process.env.CHROMIUM ?? '/usr/bin/chromium',
    headless: true,
    args: [...BASE_FLAGS, ...flags],
  });
}

const TYPES = {
  '.html': 'text/html; charset=utf-8',
  '.js': 'text/javascript; charset=utf-8',
  '.css': 'text/css; charset=utf-8',
  '.wasm': 'application/wasm',
  '.ts': 'text/plain; charset=utf-8',
  '.png': 'image/png',
};

/** Serves `dir` on 127.0.0.1 at a free port: `{ url, close() }`. */
export async function serveSite(dir = siteDir) {
  if (!fs.existsSync(path.join(dir, 'index.html'))) {
    throw new Error(`${dir} has no index.html: run \`cargo xtask build-web\` first`);
  }
  const root = path.resolve(dir);
  const server = http.createServer((req, res) => {
    const urlPath = decodeURIComponent(new URL(req.url, 'http://x').pathname);
    const file = path.join(root, urlPath === '/' ? 'index.html' : urlPath);
    if (!file.startsWith(root + path.sep) || !fs.existsSync(file) || !fs.statSync(file).isFile()) {
      res.writeHead(404).end('not found\n');
      return;
    }
    res.writeHead(200, {
      'Content-Type': TYPES[path.extname(file)] ?? 'application/octet-stream',
      'Cache-Control': 'no-cache',
    });
    fs.createReadStream(file).pipe(res);
  });
  await new Promise((resolve) => server.listen(0, '127.0.0.1', resolve));
  const { port } = server.address();
  return {
    url: `http://127.0.0.1:${port}/`,
    // Open keep-alive connections too: a closed server answers nothing (the offline test).
    close: () =>
      new Promise((resolve) => {
        server.close(resolve);
        server.closeAllConnections();
      }),
  };
}

/**
 * Opens the page (`query`, e.g. "?robot=ur3") in a fresh context (a 1280 × 800 window unless
 * `viewport` says otherwise) and waits for its first frame.
 * Returns `{ page, context, errors }`; `errors` collects console errors and page errors.
 */
export async function openPage(
  browser,
  url,
  query = '',
  { timeout = 30_000, viewport = { width: 1280, height: 800 } } = {},
) {
  const context = await browser.newContext({ viewport });
  const page = await context.newPage();
  const errors = [];
  page.on('console', (msg) => {
    if (msg.type() === 'error') errors.push(msg.text());
  });
  page.on('pageerror', (error) => errors.push(error.message));
  await page.goto(url + query);
  await page.waitForFunction(() => window.reachlab?.state().frames > 0, null, { timeout });
  return { page, context, errors };
}

/** The page's `reachlab.state()`. */
export const state = (page) => page.evaluate(() => window.reachlab.state());

/** Waits until `reachlab.state().frames` exceeds `frames` (a new frame was presented). */
export const nextFrame = (page, frames, timeout = 10_000) =>
  page.waitForFunction((n) => window.reachlab.state().frames > n, frames, { timeout });

/** The page's message box: `{ visible, text, kind }`. */
export const message = (page) =>
  page.evaluate(() => {
    const box = document.getElementById('message');
    return { visible: !box.hidden, text: box.textContent, kind: box.className };
  });

/**
 * Waits until the page's policy has settled (`policyStatus` ready, none or error) and the robot
 * has stopped playing; returns the state.
 */
export async function settled(page, timeout = 30_000) {
  await page.waitForFunction(
    () => {
      const s = window.reachlab.state();
      return ['ready', 'none', 'error'].includes(s.policyStatus) && !s.playing;
    },
    null,
    { timeout },
  );
  return state(page);
}

/** The backend a suite run is for (`REACHLAB_E2E_BACKEND`, WebGL2 by default). */
export const backend = process.env.REACHLAB_E2E_BACKEND ?? 'webgl2';

/** The suite's site server and browser, set by the hooks `useSiteAndBrowser` registers (live
 * bindings: a test file that imports them sees them once its `before` has run). */
export let server;
export let browser;

/** Registers the hooks every suite file shares: before its tests, serve the built site and
 * launch Chromium on `backend` (and make the artifacts folder); after them, close both. */
export function useSiteAndBrowser() {
  before(async () => {
    server = await serveSite();
    browser = await launch(backend);
    fs.mkdirSync(artifactsDir, { recursive: true });
  });
  after(async () => {
    await browser?.close();
    await server?.close();
  });
}
