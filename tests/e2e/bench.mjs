// The playground's budgets, measured in headless Chromium on both backends. A benchmark: it
// prints figures and asserts nothing about time.
//
//   cargo xtask bench-web        (builds the site first)
//   node bench.mjs               (on an already built web/dist)
//
// - page weight: the files the page loads (wasm, js, html, css), raw and gzip -9;
// - first frame: `reachlab.state().firstFrameMs` — performance.now() when the first frame was
//   presented, i.e. milliseconds after navigation start (median of RUNS fresh loads), next to
//   the load event's time;
// - frame time: with continuous redraw (`setContinuous(true)`), `frameStats()` over the last
//   120 frames: CPU time per frame (scene, upload, encode, submit, present) and the interval
//   between frames (60 fps = 16.7 ms), idle and while the mouse drags the target (IK each move).
import fs from 'node:fs';
import path from 'node:path';
import zlib from 'node:zlib';

import { launch, openPage, serveSite, siteDir, state } from './browser.mjs';

const RUNS = 5;
const PAGE_FILES = ['playground_bg.wasm', 'playground.js', 'index.html', 'main.js', 'style.css'];
const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));
const median = (xs) => [...xs].sort((a, b) => a - b)[Math.floor(xs.length / 2)];
const f1 = (x) => x.toFixed(1);

let raw = 0;
let gzip = 0;
console.log(`page weight (${siteDir}):`);
for (const name of PAGE_FILES) {
  const bytes = fs.readFileSync(path.join(siteDir, name));
  const zipped = zlib.gzipSync(bytes, { level: 9 }).length;
  raw += bytes.length;
  gzip += zipped;
  console.log(`  ${name.padEnd(20)} ${String(bytes.length).padStart(9)} B ${String(zipped).padStart(9)} B gzip`);
}
console.log(`  ${'total'.padEnd(20)} ${String(raw).padStart(9)} B ${String(gzip).padStart(9)} B gzip = ${(gzip / 1e6).toFixed(3)} MB (budget 1.5 MB)`);

/** Continuous redraw for `ms`, optionally dragging the target back and forth meanwhile. */
async function measureFrames(page, ms, drag) {
  await page.evaluate(() => window.reachlab.setContinuous(true));
  await sleep(500); // warm up
  await page.evaluate(() => window.reachlab.setContinuous(true)); // clears the statistics
  const start = Date.now();
  if (drag) {
    const canvas = await page.locator('#playground-canvas').boundingBox();
    const [tx, ty] = (await state(page)).targetScreen;
    await page.mouse.move(canvas.x + tx, canvas.y + ty);
    await page.mouse.down();
    for (let i = 0; Date.now() - start < ms; i++) {
      const dx = 30 * Math.sin(i / 10);
      await page.mouse.move(canvas.x + tx + dx, canvas.y + ty - dx / 3);
      await sleep(8);
    }
    await page.mouse.up();
  } else {
    await sleep(ms);
  }
  const stats = await page.evaluate(() => window.reachlab.frameStats());
  await page.evaluate(() => window.reachlab.setContinuous(false));
  return stats;
}

const BACKEND_NOTE = { webgl2: 'default flags, ANGLE on SwiftShader', webgpu: 'WebGPU flags, SwiftShader Vulkan' };

/** The window sizes frame times are measured at: the e2e tests' and a small one. */
const VIEWPORTS = [
  { width: 1280, height: 800 },
  { width: 640, height: 480 },
];

const server = await serveSite();
const rows = [];
for (const backend of ['webgl2', 'webgpu']) {
  const browser = await launch(backend);
  const firsts = [];
  const loads = [];
  let page;
  let context;
  let s;
  for (let run = 0; run < RUNS; run++) {
    await context?.close();
    ({ page, context } = await openPage(browser, server.url, '?robot=ur3'));
    s = await state(page);
    firsts.push(s.firstFrameMs);
    loads.push(await page.evaluate(() => performance.getEntriesByType('navigation')[0].loadEventEnd));
  }
  await context.close();
  const frames = [];
  for (const viewport of VIEWPORTS) {
    ({ page, context } = await openPage(browser, server.url, '?robot=ur3', { viewport }));
    const canvas = (await state(page)).canvasSize;
    const idle = await measureFrames(page, 3000, false);
    const dragging = await measureFrames(page, 3000, true);
    frames.push({ canvas, idle, dragging });
    await context.close();
  }
  rows.push({ backend: s.backend, firsts, loads, frames });
  await browser.close();
}
await server.close();

for (const r of rows) {
  console.log(`\n${r.backend} (Chromium, ${BACKEND_NOTE[r.backend]}):`);
  console.log(`  first frame: median ${f1(median(r.firsts))} ms after navigation (runs: ${r.firsts.map((x) => x.toFixed(0)).join(', ')}); load event at ${f1(median(r.loads))} ms (budget: first frame ≤ 1500 ms)`);
  for (const { canvas, idle, dragging } of r.frames) {
    for (const [mode, st] of [['idle', idle], ['dragging', dragging]]) {
      const label = `${canvas.join('×')} canvas, ${mode}`;
      console.log(
        `  ${label.padEnd(26)}: ${f1(st.fps)} fps, interval ${f1(st.intervalMeanMs)} ms; ` +
          `CPU per frame mean ${f1(st.cpuMeanMs)} ms, p95 ${f1(st.cpuP95Ms)} ms, max ${f1(st.cpuMaxMs)} ms (${st.frames} frames)`,
      );
    }
  }
}
