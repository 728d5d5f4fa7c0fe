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
//   120 frames: CPU time per frame (the whole animation-frame callback: playback, planning,
//   scene, upload, encode, submit, present) and the interval between frames (60 fps = 16.7 ms),
//   idle and while the mouse drags the target (IK each move), and while the demo loop plays
//   plans (Policy mode: a plan per episode, each step's LSPB samples every frame);
// - the policy in wasm (`reachlab.benchmark`): one environment step with the policy (forward
//   pass, IK, collision checks), median and p90, and runs of 100 steps (a 100-step plan's work);
// - first planned motion: `state().firstMotionMs` — performance.now() when the policy first
//   moved the robot along a plan after navigation (manifest and policy fetched, planned, played);
// - the default policy's transfer size (policy.json + weights, gzip).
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
const manifest = JSON.parse(fs.readFileSync(path.join(siteDir, 'policies/manifest.json'), 'utf8'));
console.log(`policies (fetched when chosen; manifest ${fs.statSync(path.join(siteDir, 'policies/manifest.json')).size} B):`);
for (const p of manifest.policies) {
  const files = p.files.filter((f) => f.name === 'policy.json' || f.name === p.weights);
  const bytes = files.reduce((a, f) => a + f.bytes, 0);
  const zipped = files.reduce((a, f) => a + f.gzip_bytes, 0);
  console.log(`  ${p.id.padEnd(28)} ${String(bytes).padStart(9)} B ${String(zipped).padStart(9)} B gzip`);
}

const quantile = (xs, q) => {
  const s = [...xs].sort((a, b) => a - b);
  return s[Math.min(s.length - 1, Math.floor(q * s.length))];
};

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

/** Continuous playback of the demo loop for `ms`; the frame statistics of its last 120 frames. */
async function measurePlaying(page, ms) {
  await page.evaluate(() => window.reachlab.startDemo());
  await sleep(1000); // warm up
  await page.evaluate(() => window.reachlab.setContinuous(false)); // clears the statistics
  await sleep(ms);
  const stats = await page.evaluate(() => window.reachlab.frameStats());
  const demo = (await page.evaluate(() => window.reachlab.stopDemo())).demo;
  return { stats, demo };
}

/**
 * Training in the tab: the fast preset (UR3, E1, TD3, seed 0, greedy evaluation every 1,000
 * steps) while the page redraws every frame; the main thread's frame intervals from
 * requestAnimationFrame meanwhile.
 */
async function measureTraining(browser) {
  const { page, context } = await openPage(browser, server.url, '?robot=ur3&env=e1');
  await page.evaluate(() => window.reachlab.train.forget());
  // requestAnimationFrame intervals on the main thread, in phases.
  await page.evaluate(() => {
    window.__phase = 'baseline';
    window.__frames = { baseline: [], drawing: [], idle: [] };
    let last = performance.now();
    const tick = (t) => {
      window.__frames[window.__phase]?.push(t - last);
      last = t;
      if (!window.__stopFrames) requestAnimationFrame(tick);
    };
    requestAnimationFrame(tick);
    window.reachlab.setContinuous(true);
  });
  // Baseline: the page redrawing every frame, nothing training.
  await sleep(5000);
  await page.evaluate(() => {
    window.__phase = 'drawing';
  });
  await page.evaluate(() => window.reachlab.train.start({ algo: 'td3', preset: 'fast', seed: 0, evaluateEvery: 1000 }));
  // While training: first redrawing every frame, then with the page's own drawing idle (the
  // frame loop asleep, so the intervals are the main thread's alone, not the software
  // rasteriser's).
  await sleep(20000);
  await page.evaluate(() => {
    window.reachlab.setContinuous(false);
    window.__phase = 'idle';
  });
  const done = await page.evaluate(() => window.reachlab.train.until((s) => s.state === 'finished', 600_000));
  const intervals = await page.evaluate(() => {
    window.__stopFrames = true;
    const f = window.__frames;
    return { baseline: f.baseline.slice(2), drawing: f.drawing.slice(2), idle: f.idle.slice(2) };
  });
  await context.close();
  const first = done.evaluations.find((e) => e.metrics.success_rate >= 0.98);
  return { done, intervals, first };
}

const server = await serveSite();
const rows = [];
for (const backend of ['webgl2', 'webgpu']) {
  const browser = await launch(backend);
  const firsts = [];
  const loads = [];
  const motions = [];
  let page;
  let context;
  let s;
  for (let run = 0; run < RUNS; run++) {
    await context?.close();
    ({ page, context } = await openPage(browser, server.url, '?robot=ur3'));
    await page.waitForFunction(() => window.reachlab.state().firstMotionMs !== null, null, { timeout: 30_000 });
    s = await state(page);
    firsts.push(s.firstFrameMs);
    motions.push(s.firstMotionMs);
    loads.push(await page.evaluate(() => performance.getEntriesByType('navigation')[0].loadEventEnd));
  }
  // The policy in wasm: single steps and 100-step runs.
  const policy = await page.evaluate(() => window.reachlab.benchmark(1000, 30));
  const playing = await measurePlaying(page, 4000);
  await context.close();
  const frames = [];
  for (const viewport of VIEWPORTS) {
    ({ page, context } = await openPage(browser, server.url, '?robot=ur3&mode=ik', { viewport }));
    const canvas = (await state(page)).canvasSize;
    const idle = await measureFrames(page, 3000, false);
    const dragging = await measureFrames(page, 3000, true);
    frames.push({ canvas, idle, dragging });
    await context.close();
  }
  const training = await measureTraining(browser);
  rows.push({ backend: s.backend, firsts, loads, motions, policy, playing, frames, training });
  await browser.close();
}
await server.close();

for (const r of rows) {
  console.log(`\n${r.backend} (Chromium, ${BACKEND_NOTE[r.backend]}):`);
  console.log(`  first frame: median ${f1(median(r.firsts))} ms after navigation (runs: ${r.firsts.map((x) => x.toFixed(0)).join(', ')}); load event at ${f1(median(r.loads))} ms (budget: first frame ≤ 1500 ms)`);
  console.log(`  first planned motion: median ${f1(median(r.motions))} ms after navigation (runs: ${r.motions.map((x) => x.toFixed(0)).join(', ')}; budget ≤ 2000 ms)`);
  const p = r.policy;
  console.log(
    `  policy step in wasm (forward + IK + collision, ${p.stepMs.length} steps): median ${p.stepMs.length ? quantile(p.stepMs, 0.5).toFixed(3) : '-'} ms, ` +
      `p90 ${quantile(p.stepMs, 0.9).toFixed(3)} ms; batches of 10: median ${quantile(p.batchMs, 0.5).toFixed(3)} ms, p90 ${quantile(p.batchMs, 0.9).toFixed(3)} ms per step (budget ≤ 0.5 ms)`,
  );
  console.log(
    `  100 steps (a 100-step plan's work, ${p.planMs.length} runs): median ${quantile(p.planMs, 0.5).toFixed(1)} ms, p90 ${quantile(p.planMs, 0.9).toFixed(1)} ms (budget ≤ 30 ms)`,
  );
  const st = r.playing.stats;
  console.log(
    `  playing (demo loop, ${r.playing.demo?.episodes ?? 0} episodes): ${f1(st.fps)} fps; CPU per frame median ${f1(st.cpuMedianMs)} ms, ` +
      `mean ${f1(st.cpuMeanMs)} ms, p95 ${f1(st.cpuP95Ms)} ms, max ${f1(st.cpuMaxMs)} ms (${st.frames} frames; budget median ≤ 8 ms)`,
  );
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

// Training in the tab beside the same run natively (REACHLAB_TRAIN_BIN: `train bench --fast
// --only ur3/e1 --json`, run here so that both figures come from one run of the benchmark).
let native = null;
if (process.env.REACHLAB_TRAIN_BIN) {
  const { execFileSync } = await import('node:child_process');
  const out = execFileSync(process.env.REACHLAB_TRAIN_BIN, ['bench', '--fast', '--only', 'ur3/e1', '--json'], { encoding: 'utf8' });
  native = JSON.parse(out.trim().split('\n').pop());
}
console.log('\ntraining in the tab (fast preset, UR3 E1, TD3, seed 0, 12,000 steps; greedy evaluation every 1,000 steps, not timed):');
if (native) {
  console.log(
    `  natively (one thread, simd): ${f1(native.steps_per_s)} steps/s; first at >= 0.98: ${native.first_steps ?? '-'} steps, ${native.first_s != null ? f1(native.first_s) + ' s' : '-'}; ` +
      `at 12,000: ${native.success_rate}, ${f1(1000 * native.mean_abs_position_error)} mm`,
  );
}
for (const r of rows) {
  const t = r.training;
  const last = t.done.evaluations.at(-1);
  const trainingS = last.trainingMs / 1000;
  const sps = t.done.progress.timesteps / trainingS;
  console.log(
    `  ${r.backend} tab: ${f1(sps)} steps/s (training alone)${native ? `, ${(sps / native.steps_per_s).toFixed(2)} of native` : ''}; ` +
      `first at >= 0.98: ${t.first ? `${t.first.timesteps} steps, ${f1(t.first.trainingMs / 1000)} s` : 'not reached'}; ` +
      `at 12,000: ${last.metrics.success_rate}, ${f1(1000 * last.metrics.mean_abs_position_error)} mm; wall time ${f1(t.done.elapsedMs / 1000)} s with the evaluations`,
  );
  for (const [label, xs] of [
    ['redrawing every frame, before training (baseline)', t.intervals.baseline],
    ['redrawing every frame, while training', t.intervals.drawing],
    ["page's drawing idle, while training", t.intervals.idle],
  ]) {
    console.log(
      `  ${r.backend} main thread, ${label} (${xs.length} frames): frame interval median ${f1(quantile(xs, 0.5))} ms, ` +
        `p99 ${f1(quantile(xs, 0.99))} ms, max ${f1(Math.max(...xs))} ms (target p99 <= 33 ms)`,
    );
  }
}