// End-to-end tests of Compare in headless Chromium (node --test): the policy's plan beside
// RRT-Connect's path on the scene shown. The planner's tool path is drawn in violet beside the
// policy's, the table measures both alike, either side plays, the comparison lasts exactly as
// long as its scene, and a planner that finds no path says why.
//
//   REACHLAB_E2E_BACKEND=webgl2|webgpu node --test compare.test.mjs
import assert from 'node:assert/strict';
import { test } from 'node:test';

import { backend, browser, openPage, server, settled, state, useSiteAndBrowser } from './browser.mjs';

useSiteAndBrowser();

const distance = (a, b) => Math.hypot(...a.map((v, i) => v - b[i]));
const pathLength = (path) => path.slice(1).reduce((s, p, i) => s + distance(p, path[i]), 0);

/**
 * Pixels of the canvas that changed between two screenshots and are violet (the planner's
 * path: blue high, red above green), with their bounding box; decoded in the page.
 */
function violetChange(page, before, after) {
  return page.evaluate(
    async ([a, b]) => {
      const decode = async (base64) => {
        const bytes = Uint8Array.from(atob(base64), (c) => c.charCodeAt(0));
        const bitmap = await createImageBitmap(new Blob([bytes], { type: 'image/png' }));
        const context = new OffscreenCanvas(bitmap.width, bitmap.height).getContext('2d');
        context.drawImage(bitmap, 0, 0);
        return context.getImageData(0, 0, bitmap.width, bitmap.height);
      };
      const [x, y] = await Promise.all([decode(a), decode(b)]);
      let count = 0;
      const box = { minX: Infinity, minY: Infinity, maxX: -Infinity, maxY: -Infinity };
      for (let i = 0; i < y.data.length; i += 4) {
        const [r, g, bl] = [y.data[i], y.data[i + 1], y.data[i + 2]];
        const changed = Math.max(...[0, 1, 2].map((k) => Math.abs(x.data[i + k] - y.data[i + k]))) > 24;
        if (changed && bl > 180 && bl - g > 50 && r > g + 20) {
          count += 1;
          const px = (i / 4) % y.width;
          const py = Math.floor(i / 4 / y.width);
          box.minX = Math.min(box.minX, px);
          box.maxX = Math.max(box.maxX, px);
          box.minY = Math.min(box.minY, py);
          box.maxY = Math.max(box.maxY, py);
        }
      }
      return { count, box, width: y.width, height: y.height };
    },
    [before.toString('base64'), after.toString('base64')],
  );
}

test('Compare: RRT-Connect beside the E3 policy, drawn, tabled, played, and gone with its scene', async () => {
  const { page, context, errors } = await openPage(browser, server.url, '?robot=ur3&env=e3&mode=policy');
  let s = await settled(page);
  assert.equal(s.backend, backend);
  assert.equal(s.policyStatus, 'ready', `no E3 policy: ${s.policyMessage}`);
  assert.equal(await page.isDisabled('#play-planner'), true, 'nothing to play before Compare');
  assert.equal(await page.isHidden('#compare-table'), true);
  assert.equal(await page.evaluate(() => window.reachlab.comparison()), null);

  // An obstacle halfway along the straight way to a far corner of the target box.
  s = await page.evaluate(() => window.reachlab.reset());
  const home = s.ee;
  const target = [0.3875, 0.15, 0.1625];
  const obstacle = home.map((v, i) => (v + target[i]) / 2);
  await page.evaluate(([o]) => window.reachlab.setObstacle(o, 0.04), [obstacle]);
  await page.evaluate((t) => window.reachlab.setTarget(t), target);
  s = await settled(page);
  const plan = await page.evaluate(() => window.reachlab.plan());
  assert.equal(await page.isDisabled('#compare'), false);

  const canvas = page.locator('#playground-canvas');
  const before = await canvas.screenshot();
  await page.click('#compare');
  const c = await page.evaluate(() => window.reachlab.comparison());
  assert.ok(c, 'the Compare button made a comparison');
  console.log(`Compare on ${backend}: ${c.summary.join(' | ')}`);
  assert.deepEqual(await page.evaluate(() => window.reachlab.compare().summary.length), 2);

  // The policy's side is the plan shown, measured along every trajectory sample.
  assert.equal(c.policy.id, s.policy);
  assert.equal(c.policy.outcome, plan.outcome);
  assert.equal(c.policy.steps, plan.steps);
  assert.ok(c.policy.path.length > plan.path.length, 'densely sampled');
  assert.ok(Math.abs(c.policy.toolLength - pathLength(c.policy.path)) < 1e-6);
  assert.ok(c.policy.planMs >= 0 && c.planner.planMs > 0);
  // The planner found a path that ends at the target and keeps clear of the obstacle.
  assert.equal(c.planner.name, 'RRT-Connect');
  assert.equal(c.planner.found, true, c.planner.error);
  assert.ok(c.planner.waypoints.length >= 2 && c.planner.samples > 0);
  const end = c.planner.path.at(-1);
  assert.ok(distance(end, plan.target) < 1e-3, `the planner's path ends ${distance(end, plan.target)} m from the target`);
  assert.ok(c.planner.minClearance > 0, `clearance ${c.planner.minClearance}`);
  assert.ok(c.planner.toolLength >= distance(c.planner.path[0], end) - 1e-6);
  assert.ok(Math.abs(c.planner.toolLength - pathLength(c.planner.path)) < 1e-6);
  assert.ok(c.planner.jointLength > 0);

  // The table: a row per side, the policy in cyan, the planner in violet.
  const rows = await page.$$eval('#compare-table tbody tr', (trs) =>
    trs.map((tr) => ({ name: tr.querySelector('th').textContent, cls: tr.querySelector('th').className })),
  );
  assert.deepEqual(rows, [
    { name: `policy ${c.policy.id}`, cls: 'cyan' },
    { name: 'RRT-Connect', cls: 'violet' },
  ]);
  assert.equal(await page.isDisabled('#play-planner'), false);
  assert.equal(await page.isDisabled('#play-policy'), false);

  // The violet path is on the canvas, around where its middle projects.
  await page.evaluate(() => window.reachlab.pause());
  const after = await canvas.screenshot();
  const violet = await violetChange(page, before, after);
  const middle = await page.evaluate((p) => window.reachlab.project(p), c.planner.path[c.planner.path.length >> 1]);
  console.log(`violet pixels: ${violet.count}, box ${JSON.stringify(violet.box)}, path middle at ${middle}`);
  assert.ok(violet.count > 30, `only ${violet.count} violet pixels appeared`);
  const scaleX = violet.width / (await canvas.boundingBox()).width;
  const [mx, my] = middle.map((v) => v * scaleX);
  const margin = 12 * scaleX;
  assert.ok(
    mx >= violet.box.minX - margin && mx <= violet.box.maxX + margin && my >= violet.box.minY - margin && my <= violet.box.maxY + margin,
    `the path's middle (${mx}, ${my}) lies outside the violet pixels' box`,
  );
  await page.evaluate(() => window.reachlab.play());

  // Playing the planner's path: from the plan's start to the planner's goal.
  await page.evaluate(() => window.reachlab.setSpeed(4));
  await page.evaluate(() => window.reachlab.pause());
  s = await page.evaluate(() => window.reachlab.playCompared('planner'));
  assert.deepEqual(s.joints, c.planner.waypoints[0], 'the robot starts where the plan starts');
  assert.equal((await page.evaluate(() => window.reachlab.comparison())).playing, 'planner');
  s = await page.evaluate(() => window.reachlab.play());
  assert.equal(s.playing, true);
  s = await settled(page);
  const goal = c.planner.waypoints.at(-1);
  assert.ok(s.joints.every((q, i) => Math.abs(q - goal[i]) < 1e-9), `joints ${s.joints}, goal ${goal}`);
  assert.ok(s.distance < 1e-3, `tool ${s.distance} m from the target`);
  assert.ok(await page.evaluate(() => window.reachlab.comparison()), 'playing keeps the comparison');
  // And the policy's plan again, from its button.
  await page.click('#play-policy');
  s = await settled(page);
  assert.ok(distance(s.ee, plan.path.at(-1)) < 1e-5, `the policy's plan ends at ${s.ee}`);
  assert.equal(await page.evaluate(() => window.reachlab.comparison().playing), null);

  // A new target: the comparison was of another scene.
  await page.evaluate(() => window.reachlab.setTarget([0.3, 0.1, 0.1]));
  await settled(page);
  assert.equal(await page.evaluate(() => window.reachlab.comparison()), null);
  assert.equal(await page.isHidden('#compare-table'), true);
  assert.equal(await page.isDisabled('#play-planner'), true);
  await assert.rejects(
    page.evaluate(() => window.reachlab.playCompared('planner')),
    /no comparison of this scene: press Compare first/,
  );
  await assert.rejects(page.evaluate(() => window.reachlab.playCompared('rrt')), /unknown side `rrt`/);
  assert.deepEqual(errors, []);
  await context.close();
});

test('Compare: a target inside the obstacle gets the planner\'s reason, not a path', async () => {
  const { page, context, errors } = await openPage(browser, server.url, '?robot=ur3&env=e2&mode=policy');
  let s = await settled(page);
  assert.equal(s.policyStatus, 'ready', `no E2 policy: ${s.policyMessage}`);
  s = await page.evaluate((o) => window.reachlab.setTarget(o), s.obstacle);
  await settled(page);
  const c = await page.evaluate(() => window.reachlab.compare());
  assert.equal(c.planner.found, false);
  assert.match(c.planner.error, /goal configuration is invalid|IK found no configuration/);
  assert.deepEqual(c.planner.waypoints, []);
  const row = await page.textContent('#compare-table tbody tr:last-child');
  assert.match(row, /RRT-Connect.*(invalid|IK found no)/);
  assert.equal(await page.isDisabled('#play-planner'), true);
  assert.equal(await page.isDisabled('#play-policy'), false);
  await assert.rejects(page.evaluate(() => window.reachlab.playCompared('planner')), /RRT-Connect found no path here/);
  // IK mode has no plan to compare.
  await page.evaluate(() => window.reachlab.setMode('ik'));
  await assert.rejects(page.evaluate(() => window.reachlab.compare()), /no policy is loaded/);
  assert.deepEqual(errors.filter((e) => !/found no path|no policy is loaded/.test(e)), []);
  await context.close();
});
