// End-to-end tests of the playground's Policy mode in headless Chromium (node --test): the
// trained policies run in the page's wasm, plan, move, and give the same figures as the
// native trainer's `train eval`.
//
//   REACHLAB_E2E_BACKEND=webgl2|webgpu REACHLAB_E2E_EXPECTED=artifacts/expected.json \
//     node --test policy.test.mjs
//
// `cargo xtask e2e` writes REACHLAB_E2E_EXPECTED first (`train eval` of every shipped policy,
// natively). REACHLAB_UPDATE_SCREENSHOT=<path> writes the WebGL2 run's screenshot of a planned
// path there (the README's).
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { test } from 'node:test';

import { artifactsDir, backend, browser, message, openPage, server, settled, siteDir, state, useSiteAndBrowser } from './browser.mjs';

const expectedPath = process.env.REACHLAB_E2E_EXPECTED ?? path.join(artifactsDir, 'expected.json');

useSiteAndBrowser();

const sub = (a, b) => a.map((v, i) => v - b[i]);
const add = (a, b) => a.map((v, i) => v + b[i]);
const scale = (a, k) => a.map((v) => v * k);
const norm = (a) => Math.hypot(...a);
const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];

/** Drags with the mouse from canvas pixel `from` to `to` in small steps, like a hand. */
async function drag(page, from, to, { release = true, steps = 12 } = {}) {
  const canvas = await page.locator('#playground-canvas').boundingBox();
  await page.mouse.move(canvas.x + from[0], canvas.y + from[1]);
  await page.mouse.down();
  await page.mouse.move(canvas.x + to[0], canvas.y + to[1], { steps });
  if (release) await page.mouse.up();
}

/** Opens `query` in Policy mode and waits for the policy to plan and the robot to rest. */
async function openPolicy(query) {
  const opened = await openPage(browser, server.url, query);
  const s = await settled(opened.page);
  assert.equal(s.backend, backend, 'the page must draw with the backend this run is for');
  assert.equal(s.policyStatus, 'ready', `no policy: ${s.policyMessage}`);
  return opened;
}

test('every shipped policy: runEpisodes(20, seed) in the page equals `train eval` natively', async () => {
  const expected = JSON.parse(fs.readFileSync(expectedPath, 'utf8'));
  const manifest = JSON.parse(fs.readFileSync(path.join(siteDir, 'policies/manifest.json'), 'utf8'));
  const ids = manifest.policies.map((p) => p.id).sort();
  assert.deepEqual(Object.keys(expected.policies).sort(), ids, 'train eval ran on every shipped policy');
  const { page, context, errors } = await openPage(browser, server.url, '?mode=policy');
  await settled(page);
  const listed = await page.evaluate(() => window.reachlab.policies().map((p) => p.id));
  assert.deepEqual(listed.sort(), ids, 'the page lists every policy of the manifest');
  for (const entry of manifest.policies) {
    const got = await page.evaluate(
      async ({ robot, env, algo, n, seed }) => {
        window.reachlab.setRobot(robot);
        await window.reachlab.setEnv(env);
        await window.reachlab.setPolicy(algo);
        const t0 = performance.now();
        const m = await window.reachlab.runEpisodes(n, seed);
        return { ...m, ms: performance.now() - t0, policy: window.reachlab.state().policy };
      },
      { robot: entry.robot, env: entry.env, algo: entry.algo, n: expected.episodes, seed: expected.seed },
    );
    const native = expected.policies[entry.id];
    console.log(
      `${entry.id}: page success ${got.successRate}, reward ${got.meanReward}, length ${got.meanEpisodeLength}, ` +
        `error ${got.meanAbsPositionError} (${got.ms.toFixed(0)} ms for ${got.episodes} episodes); ` +
        `train eval ${native.success_rate}, ${native.mean_reward}, ${native.mean_episode_length}, ${native.mean_abs_position_error}`,
    );
    assert.equal(got.policy, entry.id);
    assert.equal(got.episodes, native.episodes);
    // The same code (eval::evaluate) on both targets. The counts are equal; the sums of
    // distances agree to a few nanometres, not to the bit: natively burn's flex matmul runs x86
    // SIMD/FMA kernels, in wasm scalar ones, so the f32 actions differ in their last bits
    // (≈ 1e-7 of a 4 cm step). 1e-7 (0.1 µm, reward in metres) is far above that noise and far
    // below any difference that matters (the thresholds are millimetres).
    assert.equal(got.successRate, native.success_rate, `${entry.id}: success rate`);
    assert.equal(got.meanEpisodeLength, native.mean_episode_length, `${entry.id}: mean length`);
    const close = (a, b) => Math.abs(a - b) <= 1e-7;
    assert.ok(close(got.meanReward, native.mean_reward), `${entry.id}: mean reward ${got.meanReward} vs ${native.mean_reward}`);
    assert.ok(
      close(got.meanAbsPositionError, native.mean_abs_position_error),
      `${entry.id}: position error ${got.meanAbsPositionError} vs ${native.mean_abs_position_error}`,
    );
  }
  assert.deepEqual(errors, []);
  await context.close();
});

test('a mouse drag of the target updates the planned path, then the robot reaches the target', async () => {
  const { page, context, errors } = await openPolicy('?robot=ur3&env=e1');
  let s = await state(page);
  const before = await page.evaluate(() => window.reachlab.plan());
  assert.equal(before.outcome, 'reached');
  const [tx, ty] = s.targetScreen;
  // Hold the button: while dragging the plan is a live preview and the robot waits.
  await drag(page, [tx, ty], [tx + 90, ty + 10], { release: false });
  await page.waitForFunction(
    (old) => window.reachlab.plan().path.at(-1).some((v, i) => Math.abs(v - old[i]) > 0.005),
    before.path.at(-1),
  );
  const preview = await page.evaluate(() => window.reachlab.plan());
  await page.waitForTimeout(300);
  const held = await state(page);
  assert.deepEqual(held.joints, s.joints, 'the robot waits while the target is dragged');
  // Paused before the release, so the screenshot shows the plan with the robot at its start.
  await page.evaluate(() => window.reachlab.pause());
  await page.mouse.up();
  const canvas = await page.locator('#playground-canvas').boundingBox();
  await page.mouse.move(canvas.x + 5, canvas.y + 5);
  s = await state(page);
  const planned = await page.evaluate(() => window.reachlab.plan());
  console.log(
    `plan ${before.summary} -> ${planned.summary}; path end ${before.path.at(-1).map((v) => v.toFixed(3))} -> ` +
      `${planned.path.at(-1).map((v) => v.toFixed(3))}; preview had ${preview.steps} steps`,
  );
  assert.notDeepEqual(planned.path, before.path, 'a new path');
  assert.ok(norm(sub(planned.target, s.target)) < 1e-6, 'planned to the new target');
  assert.equal(planned.outcome, 'reached');
  // The README's screenshot: the planned path drawn, the robot at its start.
  const shot = await page.locator('#playground-canvas').screenshot();
  fs.writeFileSync(path.join(artifactsDir, `plan-${backend}.png`), shot);
  const update = process.env.REACHLAB_UPDATE_SCREENSHOT;
  if (update && backend === 'webgl2') {
    fs.writeFileSync(update, shot);
    console.log(`wrote ${update}`);
  }
  // Play it: the robot moves along the plan and ends at the target.
  await page.evaluate(() => window.reachlab.play());
  await page.waitForFunction((n) => {
    const s = window.reachlab.state();
    return s.stepsPlayed === n && !s.playing;
  }, planned.steps);
  const done = await state(page);
  console.log(`after playing: ${done.distance.toFixed(4)} m from the target, ${done.stepsPlayed} steps played`);
  assert.equal(done.stepsPlayed, planned.steps);
  assert.ok(done.distance < 0.01, `the tool is ${done.distance} m from the target`);
  assert.ok(norm(sub(done.ee, planned.path.at(-1))) < 1e-6, 'it ended where the plan ends');
  assert.deepEqual(errors, []);
  await context.close();
});

test('E2: a mouse drag of the obstacle onto the planned path changes the plan\'s outcome', async () => {
  const { page, context, errors } = await openPolicy('?robot=ur3&env=e2');
  // From the home joints to the centre of the target box: a plan of several steps.
  await page.evaluate(() => window.reachlab.pause());
  let s = await page.evaluate(() => window.reachlab.reset());
  const plan = await page.evaluate(() => window.reachlab.plan());
  assert.ok(plan.steps >= 3, `${plan.summary}`);
  assert.equal(plan.outcome, 'reached');
  assert.equal(s.obstacleMoved, false);
  // A point in the middle of the planned path, and a start beside it in the camera-facing
  // plane through it (a plane drag keeps the obstacle in that plane), where the plan is safe.
  const middle = plan.path[Math.floor(plan.path.length / 2)];
  const right = cross(s.cameraForward, [0, 0, 1]);
  const side = scale(right, 1 / norm(right));
  let start = null;
  for (const d of [0.1, -0.1, 0.13, -0.13, 0.08, -0.08, 0.16, -0.16]) {
    const p = add(middle, scale(side, d));
    s = await page.evaluate((p) => window.reachlab.setObstacle(p), p);
    if (norm(sub(s.obstacle, p)) < 1e-9 && s.plan.outcome === 'reached') {
      start = p;
      break;
    }
  }
  assert.ok(start, 'a place beside the path where the plan still reaches the target');
  const [ox, oy] = s.obstacleScreen;
  const [mx, my] = await page.evaluate((p) => window.reachlab.project(p), middle);
  await drag(page, [ox, oy], [mx, my], { steps: 15 });
  await page.waitForFunction(() => window.reachlab.plan().outcome !== 'reached');
  s = await state(page);
  const moved = await page.evaluate(() => window.reachlab.plan());
  console.log(
    `obstacle dragged to ${s.obstacle.map((v) => v.toFixed(3))} (path point ${middle.map((v) => v.toFixed(3))}, ` +
      `${(1000 * norm(sub(s.obstacle, middle))).toFixed(1)} mm away): ${moved.summary}`,
  );
  assert.equal(moved.outcome, 'obstacle_collision');
  assert.ok(s.obstacleMoved && s.policyBlindToObstacle);
  const note = await page.textContent('#obstacle-note');
  assert.match(note, /cannot see the obstacle/);
  assert.deepEqual(errors, []);
  await context.close();
});

test('play, pause, one step, speed; the demo loop is the paper\'s test, live', async () => {
  const { page, context, errors } = await openPolicy('?robot=ur3&env=e1&seed=3');
  let s = await page.evaluate(() => window.reachlab.pause());
  await page.evaluate(() => window.reachlab.setTarget([0.3, 0.1, 0.06]));
  const plan = await page.evaluate(() => window.reachlab.plan());
  s = await page.evaluate(() => window.reachlab.stepOnce());
  assert.equal(s.stepsPlayed, 1);
  assert.ok(Math.abs(norm(sub(s.ee, plan.path[1]))) < 1e-6, 'one step along the plan');
  await page.click('#step');
  assert.equal((await state(page)).stepsPlayed, 2);
  s = await page.evaluate(() => window.reachlab.setSpeed(8));
  assert.equal(s.speed, 8);
  const thrown = await page.evaluate(() => {
    try {
      window.reachlab.setSpeed(0.1);
      return null;
    } catch (error) {
      return error instanceof Error ? error.message : 'not an Error';
    }
  });
  assert.match(thrown, /speed must be 0.25 to 8/);
  await page.evaluate(() => {
    window.reachlab.play();
    window.reachlab.startDemo();
  });
  await page.waitForFunction(() => (window.reachlab.state().demo?.episodes ?? 0) >= 3, null, { timeout: 60_000 });
  s = await page.evaluate(() => window.reachlab.stopDemo());
  const demo = s.demo;
  const paper = await page.evaluate((n) => window.reachlab.runEpisodes(n, 3), demo.episodes);
  console.log(`demo: ${demo.episodes} episodes, success ${demo.successRate}, error ${demo.meanAbsPositionError}`);
  assert.equal(demo.successRate, paper.successRate);
  assert.equal(demo.meanAbsPositionError, paper.meanAbsPositionError);
  assert.match(await page.textContent('#demo-stats'), /Demo: \d+ episodes/);
  // The chart and the vectors.
  assert.equal(await page.locator('#chart svg polyline').count(), 2);
  await page.click('#vectors summary');
  await page.waitForFunction(() => document.getElementById('vectors-text').textContent.includes('action'));
  assert.deepEqual(errors, []);
  await context.close();
});

test('the success map fills in over frames without freezing the page', async () => {
  const { page, context, errors } = await openPolicy('?robot=ur3&env=e1');
  const frames = (await state(page)).frames;
  await page.evaluate(() => window.reachlab.showSuccessMap(true, 0.1));
  await page.waitForFunction(() => {
    const m = window.reachlab.successMap();
    return m.total > 0 && m.done === m.total;
  }, null, { timeout: 60_000 });
  const map = await page.evaluate(() => window.reachlab.successMap());
  const s = await state(page);
  console.log(`success map: ${map.reached} of ${map.total} reached at z = ${map.z}; ${s.frames - frames} frames meanwhile`);
  assert.ok(s.frames - frames >= 3, 'drawn over several frames');
  assert.ok(map.reached > map.total / 2);
  assert.ok(map.points.every((p) => Math.abs(p.target[2] - 0.1) < 1e-9));
  assert.match(await page.textContent('#map-status'), /planned/);
  assert.deepEqual(errors, []);
  await context.close();
});

test('a link restores the scene; unknown values in the URL show a message and fall back', async () => {
  const query = '?robot=ur3&env=e2&algo=ddpg&mode=policy&target=0.3,0.1,0.1&obstacle=0.35,-0.05,0.2&seed=5';
  const { page, context } = await openPolicy(query);
  const s = await state(page);
  assert.equal(s.env, 'e2');
  assert.equal(s.policy, 'ur3/e2/ddpg');
  assert.deepEqual(s.requestedTarget, [0.3, 0.1, 0.1]);
  assert.deepEqual(s.obstacle, [0.35, -0.05, 0.2]);
  assert.equal(s.seed, 5);
  await page.click('#copy-link');
  const link = await page.inputValue('#link');
  for (const part of ['robot=ur3', 'env=e2', 'algo=ddpg', 'mode=policy', 'target=0.3,0.1,0.1', 'obstacle=0.35,-0.05,0.2', 'seed=5']) {
    assert.ok(link.includes(part), `${part} in ${link}`);
  }
  assert.equal(await page.evaluate(() => window.reachlab.link()), link);
  await context.close();

  const bad = await openPage(browser, server.url, '?robot=ur3&env=e9&algo=ppo&mode=fly&target=1,2');
  const t = await settled(bad.page);
  const box = await message(bad.page);
  assert.ok(box.visible);
  assert.match(box.text, /unknown environment `e9`/);
  assert.match(box.text, /unknown mode `fly`/);
  assert.match(box.text, /target=1,2/);
  assert.match(box.text, /no policy `ppo` for ur3 in e1/);
  assert.equal(t.env, 'e1');
  assert.equal(t.policy, 'ur3/e1/td3', 'the default policy');
  await bad.context.close();
});

test('bad policy files show an error and the page stays usable in IK mode; bad input throws', async () => {
  const weights = fs.readFileSync(path.join(siteDir, 'policies/ur3/e1/td3/actor.bpk'));
  const json = JSON.parse(fs.readFileSync(path.join(siteDir, 'policies/ur3/e1/td3/policy.json'), 'utf8'));
  const cases = [
    ['missing weights', '**/policies/ur3/e1/td3/actor.bpk', (r) => r.fulfill({ status: 404, body: 'not found' }), /HTTP 404/],
    ['truncated weights', '**/policies/ur3/e1/td3/actor.bpk', (r) => r.fulfill({ body: weights.subarray(0, weights.length >> 1) }), /weights/],
    ['weights of the wrong shape', '**/policies/ur3/e1/td3/policy.json',
      (r) => r.fulfill({ body: JSON.stringify({ ...json, network: { ...json.network, hidden: [64, 64] } }) }), /weights do not fit/],
    ['not JSON', '**/policies/ur3/e1/td3/policy.json', (r) => r.fulfill({ body: 'this is not JSON' }), /not valid/],
  ];
  for (const [name, url, handler, pattern] of cases) {
    const context = await browser.newContext({ viewport: { width: 1280, height: 800 } });
    const page = await context.newPage();
    await page.route(url, handler);
    await page.goto(`${server.url}?robot=ur3&env=e1`);
    await page.waitForFunction(() => window.reachlab?.state().policyStatus === 'error', null, { timeout: 30_000 });
    const box = await message(page);
    const s = await state(page);
    console.log(`${name}: ${box.text}`);
    assert.ok(box.visible && /error/.test(box.kind), name);
    assert.match(box.text, /could not be loaded/);
    assert.match(box.text, pattern, name);
    assert.equal(s.mode, 'ik', name);
    assert.equal(s.stopped, false);
    assert.match(await page.textContent('#policy-status'), /could not be loaded/);
    // Still usable: IK follows the target.
    const moved = await page.evaluate(() => window.reachlab.setTarget([0.3, 0.05, 0.1]));
    assert.equal(moved.ik, 'reached', name);
    await context.close();
  }

  const { page, context } = await openPolicy('?robot=ur3&env=e2');
  const thrown = await page.evaluate(async () => {
    const out = {};
    const attempt = async (name, call) => {
      try {
        await call();
        out[name] = null;
      } catch (error) {
        out[name] = error instanceof Error ? error.message : `not an Error: ${error}`;
      }
    };
    await attempt('nanTarget', () => window.reachlab.setTarget([NaN, 0, 0]));
    await attempt('stringObstacle', () => window.reachlab.setObstacle('x'));
    await attempt('shortObstacle', () => window.reachlab.setObstacle([0.3, 0.1]));
    await attempt('env', () => window.reachlab.setEnv('e7'));
    await attempt('mode', () => window.reachlab.setMode('fly'));
    await attempt('policy', () => window.reachlab.setPolicy('ppo'));
    await attempt('episodes', () => window.reachlab.runEpisodes(-1, 0));
    return out;
  });
  console.log(thrown);
  assert.match(thrown.nanTarget, /finite/);
  assert.match(thrown.stringObstacle, /setObstacle takes \[x, y, z\]/);
  assert.match(thrown.shortObstacle, /setObstacle takes \[x, y, z\]/);
  assert.match(thrown.env, /unknown environment `e7`/);
  assert.match(thrown.mode, /unknown mode `fly`/);
  assert.match(thrown.policy, /no policy `ppo`/);
  assert.match(thrown.episodes, /runEpisodes takes/);
  const s = await state(page);
  assert.equal(s.stopped, false, 'nothing panicked');
  assert.equal(s.policyStatus, 'ready');
  await context.close();
});

test('a robot and environment without a policy say so and offer IK', async () => {
  // Whatever pretrained/ ships, the page is served a manifest without the Epson's E2 policies.
  const context = await browser.newContext({ viewport: { width: 1280, height: 800 } });
  const page = await context.newPage();
  await page.route('**/policies/manifest.json', async (route) => {
    const response = await route.fetch();
    const manifest = await response.json();
    manifest.policies = manifest.policies.filter((p) => !(p.robot === 'epson_ls3_b401s' && p.env === 'e2'));
    await route.fulfill({ response, body: JSON.stringify(manifest) });
  });
  await page.goto(`${server.url}?robot=epson_ls3_b401s&env=e2`);
  await page.waitForFunction(() => window.reachlab?.state().policyStatus === 'none', null, { timeout: 30_000 });
  const s = await state(page);
  assert.equal(s.policyActive, false);
  assert.match(await page.textContent('#policy-status'), /No trained policy for the Epson LS3-B401S \(SCARA\) in E2/);
  const moved = await page.evaluate(() => window.reachlab.setTarget(window.reachlab.state().target));
  assert.equal(moved.ik, 'reached', 'IK follows');
  const refused = await page.evaluate(() => window.reachlab.setMode('policy').then(() => null, (e) => e.message));
  assert.match(refused, /no policy is loaded for epson_ls3_b401s in e2/);
  assert.equal((await state(page)).stopped, false);
  await context.close();
});
