// End-to-end tests of the playground page in headless Chromium (node --test).
//
//   REACHLAB_E2E_BACKEND=webgl2|webgpu node --test playground.test.mjs
//
// webgl2 launches Chromium with the base flags only (the page falls back to WebGL2); webgpu
// adds the SwiftShader Vulkan set (the page picks WebGPU). Each test asserts the backend the
// page reports, so a run cannot silently test the other one. Screenshots go to artifacts/;
// REACHLAB_UPDATE_SCREENSHOT=<path> also writes the WebGL2 run's canvas there (the README's).
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { test } from 'node:test';

import { artifactsDir, backend, browser, message, nextFrame, openPage, server, state, useSiteAndBrowser } from './browser.mjs';

useSiteAndBrowser();

const distance = (a, b) => Math.hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);


/** Decodes a PNG in the page and returns the RGBA of pixel (x, y). */
const pngPixel = (page, png, x, y) =>
  page.evaluate(
    async ([base64, x, y]) => {
      // Decoded from bytes, not fetched: the page's CSP allows same-origin fetches only.
      const bytes = Uint8Array.from(atob(base64), (c) => c.charCodeAt(0));
      const bitmap = await createImageBitmap(new Blob([bytes], { type: 'image/png' }));
      const context = new OffscreenCanvas(bitmap.width, bitmap.height).getContext('2d');
      context.drawImage(bitmap, 0, 0);
      return Array.from(context.getImageData(x, y, 1, 1).data);
    },
    [png.toString('base64'), x, y],
  );

/** `scene::BACKGROUND` ([0.12, 0.13, 0.15], sRGB) as 8-bit values. */
const BACKGROUND = [31, 33, 38];

/**
 * Counts the pixels that differ between two PNG screenshots of the same size, and their
 * bounding box, decoding them in the page (the browser's PNG decoder).
 */
function comparePngs(page, a, b) {
  return page.evaluate(
    async ([a, b]) => {
      const decode = async (base64) => {
        const bytes = Uint8Array.from(atob(base64), (c) => c.charCodeAt(0));
        const bitmap = await createImageBitmap(new Blob([bytes], { type: 'image/png' }));
        const canvas = new OffscreenCanvas(bitmap.width, bitmap.height);
        const context = canvas.getContext('2d');
        context.drawImage(bitmap, 0, 0);
        return context.getImageData(0, 0, bitmap.width, bitmap.height);
      };
      const [x, y] = await Promise.all([decode(a), decode(b)]);
      let count = 0;
      const box = { minX: Infinity, minY: Infinity, maxX: -Infinity, maxY: -Infinity };
      for (let i = 0; i < x.data.length; i += 4) {
        const d = Math.max(
          Math.abs(x.data[i] - y.data[i]),
          Math.abs(x.data[i + 1] - y.data[i + 1]),
          Math.abs(x.data[i + 2] - y.data[i + 2]),
        );
        if (d > 24) {
          count++;
          const px = (i / 4) % x.width;
          const py = Math.floor(i / 4 / x.width);
          box.minX = Math.min(box.minX, px);
          box.maxX = Math.max(box.maxX, px);
          box.minY = Math.min(box.minY, py);
          box.maxY = Math.max(box.maxY, py);
        }
      }
      return { count, total: x.width * x.height, width: x.width, height: x.height, box };
    },
    [a.toString('base64'), b.toString('base64')],
  );
}

test(`loads and draws its first frame on ${backend}`, async () => {
  const { page, context, errors } = await openPage(browser, server.url, '?robot=ur3&mode=ik');
  const s = await state(page);
  console.log(
    `backend ${s.backend}; first frame at ${s.firstFrameMs.toFixed(0)} ms after navigation`,
  );
  assert.equal(s.backend, backend, 'the page must draw with the backend this run is for');
  assert.equal(s.robot, 'ur3');
  assert.equal(s.ik, 'reached');
  assert.ok(s.distance < 1e-6, `the tool is ${s.distance} m from the target`);
  assert.equal(s.joints.length, 6);
  const status = await page.textContent('#status');
  assert.match(status, /Universal Robots UR3 · (WebGPU|WebGL2) · EE \(/);
  assert.equal((await message(page)).visible, false);
  // The canvas shows the scene's colours as they are (sRGB handled right on either backend).
  const corner = await pngPixel(page, await page.locator('#playground-canvas').screenshot(), 4, 4);
  assert.ok(
    BACKGROUND.every((c, i) => Math.abs(corner[i] - c) <= 3),
    `background pixel ${corner}, expected ${BACKGROUND}`,
  );
  assert.deepEqual(errors, []);
  await context.close();
});

test('IK mode: switches robot, drags the target with the mouse, and the robot follows', async () => {
  const { page, context, errors } = await openPage(browser, server.url, '?robot=abb_irb_120&mode=ik');
  let s = await state(page);
  assert.equal(s.robot, 'abb_irb_120');
  await page.selectOption('#robot', 'ur3');
  await page.waitForFunction(
    (n) => {
      const s = window.reachlab.state();
      return s.robot === 'ur3' && s.frames > n;
    },
    s.frames,
  );
  assert.match(page.url(), /[?&]robot=ur3(&|$)/);
  assert.equal(await page.locator('#joints input[type=range]').count(), 6);

  const before = await state(page);
  const canvas = await page.locator('#playground-canvas').boundingBox();
  const [tx, ty] = before.targetScreen;
  // Grab the sphere and drag it 45 px left and 15 px up, in small steps like a hand would.
  await page.mouse.move(canvas.x + tx, canvas.y + ty);
  await page.mouse.down();
  await page.mouse.move(canvas.x + tx - 45, canvas.y + ty - 15, { steps: 10 });
  await page.mouse.up();
  // Off the handles, so the screenshot shows them unhighlighted.
  await page.mouse.move(canvas.x + 5, canvas.y + 5);
  await page.waitForFunction(
    (old) => window.reachlab.state().target.some((v, i) => Math.abs(v - old[i]) > 1e-3),
    before.target,
  );
  await nextFrame(page, before.frames);
  const moved = await state(page);
  console.log(
    `target ${before.target.map((v) => v.toFixed(3))} -> ${moved.target.map((v) => v.toFixed(3))}; ` +
      `tool ${distance(before.ee, moved.target).toFixed(4)} m -> ${moved.distance.toFixed(4)} m from it; IK ${moved.ik}`,
  );
  assert.ok(
    moved.distance < distance(before.ee, moved.target) - 0.005,
    'the tool moved toward the new target',
  );
  assert.equal(moved.ik, 'reached');

  // The robot is on the canvas: the screenshot differs from one without the robot around the
  // tool, over a good part of the canvas.
  const shot = await page.locator('#playground-canvas').screenshot();
  fs.writeFileSync(path.join(artifactsDir, `playground-${backend}.png`), shot);
  const frames = (await state(page)).frames;
  await page.evaluate(() => window.reachlab.showRobot(false));
  await nextFrame(page, frames);
  const bare = await page.locator('#playground-canvas').screenshot();
  await page.evaluate(() => window.reachlab.showRobot(true));
  const diff = await comparePngs(page, shot, bare);
  console.log(
    `robot covers ${diff.count} of ${diff.total} canvas pixels, ` +
      `x ${diff.box.minX}..${diff.box.maxX}, y ${diff.box.minY}..${diff.box.maxY}`,
  );
  assert.ok(diff.count > diff.total / 100, `the robot covers only ${diff.count} pixels`);
  const [ex, ey] = moved.eeScreen.map((v, i) => v * (i === 0 ? diff.width / canvas.width : diff.height / canvas.height));
  const margin = 0.05 * diff.width;
  assert.ok(
    ex > diff.box.minX - margin && ex < diff.box.maxX + margin &&
      ey > diff.box.minY - margin && ey < diff.box.maxY + margin,
    `the tool (${ex}, ${ey}) is not where the robot was drawn`,
  );
  assert.deepEqual(errors, []);
  await context.close();
});

test('an unknown robot in the URL shows a message and the UR3', async () => {
  const { page, context } = await openPage(browser, server.url, '?robot=r2d2');
  const s = await state(page);
  assert.equal(s.robot, 'ur3');
  const box = await message(page);
  assert.ok(box.visible, 'a message is shown');
  assert.match(box.text, /unknown robot `r2d2`/);
  assert.match(box.text, /Universal Robots UR3/);
  await context.close();
});

test('scripted calls: a target outside the search box is clamped; bad input throws', async () => {
  const { page, context } = await openPage(browser, server.url, '?robot=ur3&mode=ik');
  const s = await page.evaluate(() => window.reachlab.setTarget([5, 5, 5]));
  assert.equal(s.clamped, true);
  assert.equal(s.ik, 'unreachable');
  assert.deepEqual(s.requestedTarget, [5, 5, 5]);
  assert.ok(s.target.every((v, i) => v < s.requestedTarget[i]), 'clamped to the box boundary');
  assert.match(s.status, /unreachable \(target clamped to the search box\)/);
  await nextFrame(page, s.frames);
  assert.match(await page.textContent('#status'), /clamped/);

  const thrown = await page.evaluate(() => {
    const out = [];
    for (const call of [
      () => window.reachlab.setRobot('nope'),
      () => window.reachlab.setTarget([1, 2]),
      () => window.reachlab.setTarget([0.3, NaN, 0.1]),
    ]) {
      try {
        call();
        out.push(null);
      } catch (error) {
        out.push(String(error.message));
      }
    }
    return out;
  });
  assert.match(thrown[0], /unknown robot `nope`/);
  assert.match(thrown[1], /takes \[x, y, z\]/);
  assert.match(thrown[2], /finite/);
  assert.equal((await state(page)).robot, 'ur3');

  const joints = await page.evaluate(() => window.reachlab.setJoints([0, -1.5, 0, -1.5, 0, 0]));
  assert.equal(joints.ik, 'manual');

  // The README's console example.
  const example = await page.evaluate(() => {
    window.reachlab.setRobot('abb_irb_120');
    const s = window.reachlab.setTarget([0.35, 0.05, 0.12]);
    return { ik: s.ik, distance: s.distance, clamped: window.reachlab.setTarget([2, 0, 0]).clamped };
  });
  assert.deepEqual({ ...example, distance: example.distance < 1e-6 }, { ik: 'reached', distance: true, clamped: true });
  const robots = await page.evaluate(() => window.reachlab.robots());
  assert.equal(robots.length, 6);
  await context.close();
});

test('a lost GPU context is replaced and the page says so, not a frozen canvas', async () => {
  const { page, context, errors } = await openPage(browser, server.url, '?robot=ur3&mode=ik');
  const frames = (await state(page)).frames;
  await page.evaluate(() => window.reachlab.simulateGpuLoss());
  await page.waitForFunction(() => /recovered|fell back/.test(document.getElementById('message').textContent));
  const box = await message(page);
  console.log(`message: ${box.text}`);
  assert.match(box.kind, /warning/);
  assert.match(box.text, /lost/);
  const s = await page.evaluate(() => window.reachlab.setTarget([0.3, 0.05, 0.1]));
  assert.equal(s.stopped, false);
  assert.equal(s.gpuLosses, 1);
  assert.equal(s.backend, backend, 'the same backend again');
  await nextFrame(page, frames);
  assert.deepEqual(errors.filter((e) => !/lost|GPU/i.test(e)), []);
  await context.close();
});

test('a panic in wasm shows a message on the page and in the console', async () => {
  const { page, context, errors } = await openPage(browser, server.url, '?robot=ur3');
  const thrown = await page.evaluate(() => {
    try {
      window.reachlab.testPanic();
      return null;
    } catch (error) {
      return String(error);
    }
  });
  assert.ok(thrown, 'the call fails');
  const box = await message(page);
  assert.ok(box.visible);
  assert.match(box.kind, /error/);
  assert.match(box.text, /crashed: .*testPanic\(\) was called/s);
  assert.ok(errors.some((e) => e.includes('testPanic() was called')), 'logged to the console');
  await context.close();
});
