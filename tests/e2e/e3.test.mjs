// End-to-end tests of E3 in headless Chromium (node --test): the obstacle the policy sees. Its
// policy plans around an obstacle set on the straight path to the target, the plan bends and
// keeps clear of it (the clearance is shown), and dragging the obstacle replans live.
//
//   REACHLAB_E2E_BACKEND=webgl2|webgpu node --test e3.test.mjs
import assert from 'node:assert/strict';
import { test } from 'node:test';

import { backend, browser, openPage, server, settled, state, useSiteAndBrowser } from './browser.mjs';

useSiteAndBrowser();

const sub = (a, b) => a.map((v, i) => v - b[i]);
const add = (a, b) => a.map((v, i) => v + b[i]);
const scale = (a, k) => a.map((v) => v * k);
const dot = (a, b) => a.reduce((s, v, i) => s + v * b[i], 0);
const norm = (a) => Math.hypot(...a);

/** The distance from `p` to the segment from `a` to `b`. */
function distanceToSegment(p, a, b) {
  const ab = sub(b, a);
  const t = Math.min(1, Math.max(0, dot(sub(p, a), ab) / dot(ab, ab)));
  return norm(sub(p, add(a, scale(ab, t))));
}

// Scenes where the obstacle blocks the straight way: the UR3 at its E3 home, a target at a corner
// or a face centre of the target box, and a sphere of E3's smallest radius halfway between the
// home tool position and the target. IK straight to the target collides with the sphere in every
// one of them (`train pairs`' straight-line planner, natively); the shipped E3 TD3 reached 10 of
// the 12 natively.
const TARGETS = [
  [0.2625, 0.05, 0.0375], [0.3875, 0.05, 0.0375], [0.2625, 0.15, 0.0375], [0.3875, 0.15, 0.0375],
  [0.2625, 0.05, 0.1625], [0.3875, 0.05, 0.1625], [0.2625, 0.15, 0.1625], [0.3875, 0.15, 0.1625],
  [0.325, 0.05, 0.1], [0.325, 0.15, 0.1], [0.2625, 0.1, 0.1], [0.3875, 0.1, 0.1],
];
/** The most scenes the policy may fail (10 of 12 reached natively: a margin of one). */
const MAX_FAILED = 3;

test('E3: the policy plans around an obstacle on the straight path, and the clearance is shown', async () => {
  const { page, context, errors } = await openPage(browser, server.url, '?robot=ur3&env=e3&mode=policy');
  let s = await settled(page);
  assert.equal(s.backend, backend);
  assert.equal(s.env, 'e3');
  assert.equal(s.policyStatus, 'ready', `no E3 policy: ${s.policyMessage}`);
  assert.equal(s.obstacleRandom, true);
  assert.ok(s.obstacle && s.obstacleRadius > 0, 'E3 shows an obstacle');
  const radius = s.obstacleRadius;
  await page.evaluate(() => window.reachlab.pause());
  s = await page.evaluate(() => window.reachlab.reset());
  const home = s.ee;
  let failed = 0;
  for (const target of TARGETS) {
    const obstacle = scale(add(home, target), 0.5);
    s = await page.evaluate(([o, r]) => window.reachlab.setObstacle(o, r), [obstacle, radius]);
    assert.deepEqual(s.obstacle, obstacle);
    s = await page.evaluate((t) => window.reachlab.setTarget(t), target);
    const plan = await page.evaluate(() => window.reachlab.plan());
    assert.deepEqual(plan.obstacle, obstacle);
    assert.equal(plan.obstacleRadius, radius);
    assert.equal(plan.clearances.length, plan.steps);
    assert.equal(plan.minClearance, Math.min(...plan.clearances));
    assert.equal(s.plan.minClearance, plan.minClearance);
    // The straight segment passes through the sphere's centre; a plan that reaches bends away.
    const bend = Math.max(...plan.path.map((p) => distanceToSegment(p, home, target)));
    console.log(
      `E3 ${s.policy} to ${target}: ${plan.summary}, min clearance ${(1000 * plan.minClearance).toFixed(1)} mm, ` +
        `${(1000 * bend).toFixed(1)} mm off the straight segment`,
    );
    if (plan.outcome !== 'reached') {
      failed += 1;
      continue;
    }
    assert.ok(plan.minClearance > 0, `clear of the obstacle: ${plan.minClearance}`);
    assert.ok(bend > radius / 2, `bends around the sphere: ${bend} m`);
    const outcome = await page.textContent('#outcome');
    assert.match(outcome, /reached in \d+ steps? · reward -?[\d.]+ · clearance to the obstacle \d+\.\d cm/);
  }
  assert.ok(failed <= MAX_FAILED, `${failed} of ${TARGETS.length} scenes failed`);
  assert.deepEqual(errors, []);
  await context.close();
});

test('E3: dragging the obstacle with the mouse replans live', async () => {
  const { page, context, errors } = await openPage(browser, server.url, '?robot=ur3&env=e3&mode=policy');
  let s = await settled(page);
  assert.equal(s.policyStatus, 'ready', `no E3 policy: ${s.policyMessage}`);
  await page.evaluate(() => window.reachlab.pause());
  s = await page.evaluate(() => window.reachlab.reset());
  const target = TARGETS[0];
  const obstacle = scale(add(s.ee, target), 0.5);
  await page.evaluate((t) => window.reachlab.setTarget(t), target);
  s = await page.evaluate((o) => window.reachlab.setObstacle(o), obstacle);
  const before = await page.evaluate(() => window.reachlab.plan());
  // Drag the obstacle's sphere sideways on screen: every move of the drag replans.
  const canvas = await page.locator('#playground-canvas').boundingBox();
  const [ox, oy] = s.obstacleScreen;
  await page.mouse.move(canvas.x + ox, canvas.y + oy);
  await page.mouse.down();
  const seen = new Set();
  for (let k = 1; k <= 6; k++) {
    await page.mouse.move(canvas.x + ox + 12 * k, canvas.y + oy - 6 * k, { steps: 2 });
    const p = await page.evaluate(() => window.reachlab.plan());
    assert.deepEqual(p.obstacle, (await state(page)).obstacle, 'the plan follows the obstacle as it moves');
    seen.add(JSON.stringify(p.path));
  }
  await page.mouse.up();
  s = await state(page);
  assert.ok(norm(sub(s.obstacle, obstacle)) > 0.01, `the obstacle moved: ${s.obstacle}`);
  assert.ok(seen.size >= 2, 'the plan changed while dragging');
  const after = await page.evaluate(() => window.reachlab.plan());
  assert.notDeepEqual(after.path, before.path);
  assert.equal(s.policyBlindToObstacle, false, 'an E3 policy sees the obstacle');
  assert.equal(await page.locator('#obstacle-note').isHidden(), true);
  // Bad input is refused and changes nothing.
  const refused = await page.evaluate(() => {
    const out = [];
    for (const r of [0, -0.01, Number.NaN, 2, 'big']) {
      try {
        window.reachlab.setObstacle([0.3, 0, 0.1], r);
        out.push(null);
      } catch (e) {
        out.push(e.message);
      }
    }
    return out;
  });
  assert.ok(refused.every((m) => typeof m === 'string' && /radius/.test(m)), JSON.stringify(refused));
  assert.deepEqual((await state(page)).obstacle, s.obstacle, 'unchanged');
  assert.deepEqual(errors, []);
  await context.close();
});
