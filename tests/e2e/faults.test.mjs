// The page survives (issue 15, item 4), in headless Chromium (node --test): a GPU lost while a
// policy plays, a panic in the module, corrupt policy files, unknown and malformed URL
// parameters, huge or malformed dropped files; it fetches only same-origin files, evaluates no
// strings as code (its CSP) and keeps working offline once loaded (its service worker).
//
//   REACHLAB_E2E_BACKEND=webgl2|webgpu node --test faults.test.mjs
//
// docs/reliability.md ("The page survives") lists each fault, what the page does and the test
// here that checks it.
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { test } from 'node:test';

import { backend, browser, message, nextFrame, openPage, server, serveSite, settled, siteDir, state, useSiteAndBrowser } from './browser.mjs';

useSiteAndBrowser();

/** `MAX_POLICY_FILE_BYTES` (crates/playground/src/catalog.rs). */
const MAX_POLICY_FILE_BYTES = 16 << 20;

/** Opens `query`, waits for the policy to plan and the robot to rest. */
async function openPolicy(query, options) {
  const opened = await openPage(browser, server.url, query, options);
  const s = await settled(opened.page);
  assert.equal(s.backend, backend, 'the page must draw with the backend this run is for');
  assert.equal(s.policyStatus, 'ready', `no policy: ${s.policyMessage}`);
  return opened;
}

/** Hides the message box (so that the next message is the only one shown). */
const clearMessage = (page) =>
  page.evaluate(() => document.getElementById('message').setAttribute('hidden', ''));

/** Waits until the message box's text matches `pattern`; returns the box. */
async function messageMatching(page, pattern, timeout = 30_000) {
  await page.waitForFunction(
    ([source, flags]) => {
      const box = document.getElementById('message');
      return !box.hidden && new RegExp(source, flags).test(box.textContent);
    },
    [pattern.source, pattern.flags],
    { timeout },
  );
  return message(page);
}

/** Candidate targets for [`longPlan`]: inside the UR3's target box, far apart. */
const TARGETS = [
  [0.3, 0.1, 0.06],
  [0.25, -0.15, 0.1],
  [0.15, 0.25, 0.2],
  [0.35, -0.05, 0.2],
  [0.2, 0.2, 0.05],
];

/**
 * Pauses, puts the target where the plan from where the robot is takes several steps and
 * reaches it (`target`, else the first of TARGETS that does), and returns the plan.
 */
async function longPlan(page, target) {
  await page.evaluate(() => window.reachlab.pause());
  let plan;
  for (const t of target ? [target] : TARGETS) {
    await page.evaluate((t) => window.reachlab.setTarget(t), t);
    plan = await page.evaluate(() => window.reachlab.plan());
    if (plan.steps >= 3 && plan.outcome === 'reached') return plan;
  }
  assert.fail(`no plan of several steps that reaches the target: ${plan.summary}`);
}

/** Plays the plan to its end and returns the state then. */
async function playToEnd(page, steps, timeout = 60_000) {
  await page.evaluate(() => window.reachlab.play());
  await page.waitForFunction(
    (n) => {
      const s = window.reachlab.state();
      return s.stepsPlayed === n && !s.playing;
    },
    steps,
    { timeout },
  );
  return state(page);
}

test('a GPU lost while a policy plays: a new device (or WebGL2), a message, and the episode goes on', async () => {
  const { page, context } = await openPolicy('?robot=ur3&env=e1&seed=3');
  const plan = await longPlan(page);
  await page.evaluate(() => window.reachlab.setSpeed(0.5));
  await page.evaluate(() => window.reachlab.play());
  await page.waitForFunction(() => window.reachlab.state().stepsPlayed >= 1);
  const during = await state(page);
  assert.ok(during.playing && during.stepsPlayed < plan.steps, 'lost in the middle of the episode');

  await page.evaluate(() => window.reachlab.simulateGpuLoss());
  let box = await messageMatching(page, /recovered|fell back/);
  console.log(`loss 1: ${box.text}`);
  assert.match(box.kind, /warning/);
  assert.match(box.text, backend === 'webgpu' ? /GPU device was lost/ : /WebGL context was lost/);
  assert.match(box.text, new RegExp(`recovered with a new ${backend === 'webgpu' ? 'WebGPU' : 'WebGL2'} device`));
  let s = await state(page);
  assert.equal(s.backend, backend);
  assert.equal(s.gpuLosses, 1);
  assert.equal(s.stopped, false);
  // A change redraws: the new GPU draws frames.
  await nextFrame(page, (await page.evaluate(() => window.reachlab.showRobot(true))).frames);
  // The episode went on through the loss and ends where the plan ends.
  let done = await playToEnd(page, plan.steps);
  assert.ok(done.distance < 0.01, `the tool is ${done.distance} m from the target`);
  const end = plan.path.at(-1);
  assert.ok(Math.hypot(...done.ee.map((v, i) => v - end[i])) < 1e-6, 'it ended where the plan ends');
  assert.match(await page.textContent('#status'), new RegExp(backend === 'webgpu' ? 'WebGPU' : 'WebGL2'));

  // When the backend the page started with cannot be had again, it falls back to WebGL2.
  await clearMessage(page);
  await page.evaluate(() => window.reachlab.simulateGpuLoss(true));
  box = await messageMatching(page, backend === 'webgpu' ? /fell back from WebGPU to WebGL2/ : /recovered with a new WebGL2 device/);
  console.log(`loss 2 (fall back): ${box.text}`);
  s = await state(page);
  assert.equal(s.backend, 'webgl2');
  assert.equal(s.gpuLosses, 2);
  // A change redraws: the new GPU draws frames.
  await nextFrame(page, (await page.evaluate(() => window.reachlab.showRobot(true))).frames);
  const second = await longPlan(page);
  done = await playToEnd(page, second.steps);
  assert.ok(done.distance < 0.01);
  assert.match(await page.textContent('#status'), /WebGL2/);

  // MAX_GPU_LOSSES (3) are recovered from; the fourth stops the page with a reload button.
  await clearMessage(page);
  await page.evaluate(() => window.reachlab.simulateGpuLoss());
  await messageMatching(page, /recovered/);
  assert.equal((await state(page)).gpuLosses, 3);
  await clearMessage(page);
  await page.evaluate(() => window.reachlab.simulateGpuLoss());
  box = await messageMatching(page, /lost 4 times/);
  console.log(`loss 4: ${box.text}`);
  assert.match(box.kind, /error/);
  assert.equal((await state(page)).stopped, true);
  assert.ok(await page.isVisible('#reload'), 'a reload button');
  await context.close();
});

test('a panic: the message names it, the page is not frozen, calls throw, the reload button reloads', async () => {
  const { page, context, errors } = await openPage(browser, server.url, '?robot=ur3&mode=ik');
  assert.equal(await page.isVisible('#reload'), false, 'no reload button while the page runs');
  const thrown = await page.evaluate(() => {
    try {
      window.reachlab.testPanic();
      return null;
    } catch (error) {
      return error instanceof Error ? error.message : `not an Error: ${error}`;
    }
  });
  console.log(`testPanic threw: ${thrown}`);
  assert.match(thrown, /The playground crashed \(.*testPanic\(\) was called.*\); reload the page/s);
  const box = await message(page);
  assert.ok(box.visible);
  assert.match(box.kind, /error/);
  assert.match(box.text, /crashed: .*testPanic\(\) was called/s);
  assert.ok(await page.isVisible('#reload'), 'a reload button');
  assert.ok(errors.some((e) => e.includes('testPanic() was called')), 'logged to the console');

  // Not frozen: the page's JS answers, calls throw at once (sync and async), input is ignored.
  const after = await page.evaluate(async () => {
    const out = { sum: 1 + 1 };
    try {
      window.reachlab.state();
    } catch (error) {
      out.state = error.message;
    }
    out.mode = await Promise.race([
      Promise.resolve()
        .then(() => window.reachlab.setMode('policy'))
        .then(() => 'resolved', (error) => error.message),
      new Promise((resolve) => setTimeout(() => resolve('hung'), 2000)),
    ]);
    out.stopped = document.documentElement.hasAttribute('data-stopped');
    return out;
  });
  assert.equal(after.sum, 2);
  assert.match(after.state, /crashed .*testPanic/s);
  assert.match(after.mode, /crashed .*testPanic/s);
  assert.equal(after.stopped, true, 'the controls are marked stopped');
  const pageErrors = errors.length;
  const canvas = await page.locator('#playground-canvas').boundingBox();
  await page.mouse.move(canvas.x + 200, canvas.y + 200);
  await page.mouse.down();
  await page.mouse.move(canvas.x + 260, canvas.y + 220, { steps: 5 });
  await page.mouse.up();
  await page.mouse.wheel(0, 120);
  await page.waitForTimeout(200);
  assert.equal(errors.length, pageErrors, `no new errors from input: ${errors.slice(pageErrors)}`);

  // The reload button reloads, and the page runs again.
  await Promise.all([page.waitForEvent('load'), page.click('#reload')]);
  await page.waitForFunction(() => window.reachlab?.state().frames > 0, null, { timeout: 30_000 });
  const s = await state(page);
  assert.equal(s.stopped, false);
  assert.equal((await message(page)).visible, false);
  assert.equal(await page.isVisible('#reload'), false);
  assert.equal(await page.evaluate(() => document.documentElement.hasAttribute('data-crashed')), false);
  await context.close();
});

test('corrupt policy files: an error naming the file and what is wrong, and other policies still load', async () => {
  const dir = path.join(siteDir, 'policies/ur3/e1/td3');
  const weights = fs.readFileSync(path.join(dir, 'actor.bpk'));
  const json = JSON.parse(fs.readFileSync(path.join(dir, 'policy.json'), 'utf8'));
  const garbled = Buffer.from(weights.map((b, i) => (b * 31 + i) & 0xff));
  // A low bit of one weight near the end: still a network of the right shapes.
  const changed = Buffer.from(weights);
  changed[weights.length - 7] ^= 1;
  const WEIGHTS = '**/policies/ur3/e1/td3/actor.bpk';
  const JSON_URL = '**/policies/ur3/e1/td3/policy.json';
  const cases = [
    ['garbled weights', WEIGHTS, (r) => r.fulfill({ body: garbled }), /policies\/ur3\/e1\/td3\/actor\.bpk: .*weights do not fit/],
    ['one weight changed', WEIGHTS, (r) => r.fulfill({ body: changed }),
      /policies\/ur3\/e1\/td3\/actor\.bpk: .*SHA-256 is [0-9a-f]{64}, not the [0-9a-f]{64} that policy\.json records/],
    ['truncated weights', WEIGHTS, (r) => r.fulfill({ body: weights.subarray(0, 1000) }), /policies\/ur3\/e1\/td3\/actor\.bpk: .*weights/],
    ['policy.json missing', JSON_URL, (r) => r.fulfill({ status: 404, body: 'not found' }), /policies\/ur3\/e1\/td3\/policy\.json: HTTP 404/],
    ['policy.json not JSON', JSON_URL, (r) => r.fulfill({ body: '{"format": "reachlab-policy/1", ' }), /policies\/ur3\/e1\/td3\/policy\.json: .*not valid/],
    ['policy.json of other shapes', JSON_URL,
      (r) => r.fulfill({ body: JSON.stringify({ ...json, network: { ...json.network, hidden: [64, 64] } }) }),
      /policies\/ur3\/e1\/td3\/actor\.bpk: .*weights do not fit/],
    // A defect found here: a policy file that loads but names another robot left the page
    // "loading" for ever, with no message (policies.rs now refuses it like any broken file).
    ['policy.json for another robot', JSON_URL,
      (r) => r.fulfill({ body: JSON.stringify({ ...json, env: { ...json.env, robot: 'abb_irb_120' } }) }),
      /trained for abb_irb_120 in e1, not for ur3 in e1/],
    ['weights over MAX_POLICY_FILE_BYTES', WEIGHTS,
      (r) => r.fulfill({ body: Buffer.alloc(MAX_POLICY_FILE_BYTES + 1) }),
      new RegExp(`actor\\.bpk: ${MAX_POLICY_FILE_BYTES + 1} bytes, more than the ${MAX_POLICY_FILE_BYTES}`)],
  ];
  for (const [name, url, handler, pattern] of cases) {
    const context = await browser.newContext({ viewport: { width: 1280, height: 800 } });
    const page = await context.newPage();
    await page.route(url, handler);
    await page.goto(`${server.url}?robot=ur3&env=e1`);
    await page.waitForFunction(() => window.reachlab?.state().policyStatus === 'error', null, { timeout: 30_000 });
    const box = await message(page);
    console.log(`${name}: ${box.text}`);
    assert.ok(box.visible && /error/.test(box.kind), name);
    assert.match(box.text, /The policy ur3\/e1\/td3 could not be loaded/, name);
    assert.match(box.text, pattern, name);
    let s = await state(page);
    assert.equal(s.mode, 'ik', name);
    assert.equal(s.stopped, false, name);
    const moved = await page.evaluate(() => window.reachlab.setTarget([0.3, 0.05, 0.1]));
    assert.equal(moved.ik, 'reached', `${name}: IK follows`);
    // Another policy of the scene loads and plans.
    s = await page.evaluate(async () => {
      await window.reachlab.setPolicy('sac');
      return window.reachlab.setMode('policy');
    });
    assert.equal(s.policy, 'ur3/e1/sac', name);
    assert.equal(s.policyStatus, 'ready', name);
    assert.equal((await page.evaluate(() => window.reachlab.plan())).outcome, 'reached', name);
    await context.close();
  }
});

test('unknown and malformed URL parameters are ignored with a notice; the good ones apply', async () => {
  const long = '9'.repeat(300);
  const query =
    `?robot=ur3&env=e2&zoom=3&robot=abb_irb_120&seed=${long}&backend=vulkan` +
    '&target=0.3,0.1,0.1&obstacle=1e999,0,0&%3Cb%3Ebold%3C%2Fb%3E=1&mode=%E0%A4%A&algo=ddpg';
  const { page, context, errors } = await openPage(browser, server.url, query);
  const s = await settled(page);
  const box = await message(page);
  console.log(`notices:\n${box.text}`);
  assert.ok(box.visible);
  assert.match(box.kind, /warning/, 'a notice, not an error');
  assert.match(box.text, /unknown URL parameter `zoom` ignored/);
  assert.match(box.text, /`robot` is given more than once; the first value counts/);
  assert.match(box.text, /`seed=` is 300 characters long \(at most 200\); ignored/);
  assert.ok(!box.text.includes(long), 'an overlong value is not echoed');
  assert.match(box.text, /unknown backend `vulkan`/);
  assert.match(box.text, /obstacle=1e999,0,0/);
  assert.match(box.text, /unknown mode/);
  assert.match(box.text, /unknown URL parameter `<b>bold<\/b>` ignored/, 'shown as text');
  assert.equal(await page.locator('#message b').count(), 0, 'never parsed as HTML');
  // The good ones still apply.
  assert.equal(s.robot, 'ur3');
  assert.equal(s.env, 'e2');
  assert.deepEqual(s.requestedTarget, [0.3, 0.1, 0.1]);
  assert.equal(s.policy, 'ur3/e2/ddpg');
  assert.equal(s.seed, 0);
  assert.equal(s.backend, backend);
  assert.equal(s.stopped, false);
  assert.deepEqual(errors, []);
  await context.close();
});

/**
 * Drops files onto the canvas (a `dragover` and a `drop` carrying a DataTransfer), as a user
 * dragging them from a file manager. Each file is `{ name, url }` (fetched in the page from the
 * site), `{ name, text }` or `{ name, size }` (that many zero bytes).
 */
function dropFiles(page, files) {
  return page.evaluate(async (files) => {
    const transfer = new DataTransfer();
    for (const f of files) {
      let body;
      if (f.url) body = await (await fetch(f.url)).blob();
      else if (f.text !== undefined) body = f.text;
      else body = new Uint8Array(f.size);
      transfer.items.add(new File([body], f.name));
    }
    const canvas = document.getElementById('playground-canvas');
    const init = { dataTransfer: transfer, bubbles: true, cancelable: true };
    canvas.dispatchEvent(new DragEvent('dragover', init));
    return canvas.dispatchEvent(new DragEvent('drop', init));
  }, files);
}

const policyFiles = (id) => [
  { name: 'policy.json', url: `policies/${id}/policy.json` },
  { name: 'actor.bpk', url: `policies/${id}/actor.bpk` },
];

test('a dropped policy plays for the robot shown; misfits, huge and malformed drops are refused', async () => {
  const { page, context, errors } = await openPolicy('?robot=ur3&env=e1');
  // ur3/e1/sac's files, as `train export` writes them, dropped while TD3 plays.
  const handled = await dropFiles(page, policyFiles('ur3/e1/sac').reverse());
  assert.equal(handled, false, 'the page takes the drop (no navigation to the file)');
  await page.waitForFunction(() => window.reachlab.state().policy?.startsWith('dropped'));
  let s = await state(page);
  assert.equal(s.policy, 'dropped: policy.json + actor.bpk');
  assert.equal(s.policyStatus, 'ready');
  assert.equal(s.mode, 'policy');
  assert.match(await page.textContent('#policy-status'), /Policy dropped: policy\.json \+ actor\.bpk plans/);
  const plan = await longPlan(page);
  const target = plan.target;
  const done = await playToEnd(page, plan.steps);
  assert.ok(done.distance < 0.01, `the dropped policy reached the target (${done.distance} m)`);
  assert.ok(!(await page.evaluate(() => window.reachlab.link())).includes('algo='), 'no link to a dropped policy');
  // It is the SAC policy: the shipped one plans the same path.
  await page.evaluate(() => window.reachlab.reset());
  const dropped = await longPlan(page, target);
  await page.evaluate(() => window.reachlab.setPolicy('sac'));
  await page.evaluate(() => window.reachlab.reset());
  const shipped = await longPlan(page, target);
  assert.deepEqual(dropped.path, shipped.path);

  const refusals = [
    ['another robot\'s policy', policyFiles('abb_irb_120/e1/td3'), /trained for abb_irb_120 in e1, not for ur3 in e1/],
    ['a file over MAX_POLICY_FILE_BYTES',
      [{ name: 'policy.json', url: 'policies/ur3/e1/td3/policy.json' }, { name: 'actor.bpk', size: MAX_POLICY_FILE_BYTES + 1 }],
      new RegExp(`\`actor\\.bpk\` is ${MAX_POLICY_FILE_BYTES + 1} bytes; a policy file may be at most ${MAX_POLICY_FILE_BYTES} bytes \\(16 MiB\\)`)],
    ['a policy.json that is not JSON', [{ name: 'policy.json', text: 'not json {' }, policyFiles('ur3/e1/td3')[1]],
      /`policy\.json`: .*not valid/],
    ['garbled weights', [policyFiles('ur3/e1/td3')[0], { name: 'actor.bpk', text: 'x'.repeat(5000) }],
      /`actor\.bpk`: .*weights do not fit/],
    ['one file', [policyFiles('ur3/e1/td3')[1]], /two files together.*got 1 file\./],
    ['three files', [...policyFiles('ur3/e1/td3'), { name: 'README.md', text: '#' }], /got 3 files/],
    ['two weights files', [policyFiles('ur3/e1/td3')[1], { name: 'critic.bpk', size: 10 }], /must be the policy\.json/],
    ['an empty file', [policyFiles('ur3/e1/td3')[0], { name: 'actor.bpk', size: 0 }], /`actor\.bpk` is empty/],
  ];
  for (const [name, files, pattern] of refusals) {
    await clearMessage(page);
    await dropFiles(page, files);
    const box = await messageMatching(page, /dropped files were refused/);
    console.log(`${name}: ${box.text}`);
    assert.match(box.text, pattern, name);
    assert.match(box.text, /The page goes on as it was/, name);
    s = await state(page);
    assert.equal(s.policy, 'ur3/e1/sac', `${name}: the policy stays`);
    assert.equal(s.policyStatus, 'ready', name);
    assert.equal(s.stopped, false, name);
  }
  assert.equal((await page.evaluate(() => window.reachlab.plan())).outcome, 'reached', 'still plans');
  assert.deepEqual(errors, []);
  await context.close();
});

test('every request is same-origin, the CSP blocks nothing the page does, and strings are not run as code', async () => {
  const context = await browser.newContext({ viewport: { width: 1280, height: 800 } });
  const requests = [];
  context.on('request', (request) => requests.push(request.url()));
  await context.addInitScript(() => {
    window.__violations = [];
    document.addEventListener('securitypolicyviolation', (e) =>
      window.__violations.push(`${e.violatedDirective} ${e.blockedURI} ${e.sample}`),
    );
  });
  const page = await context.newPage();
  const errors = [];
  page.on('console', (msg) => msg.type() === 'error' && errors.push(msg.text()));
  page.on('pageerror', (error) => errors.push(error.message));
  await page.goto(`${server.url}?robot=ur3&env=e1`);
  await page.waitForFunction(() => window.reachlab?.state().policyStatus === 'ready', null, { timeout: 30_000 });
  const csp = await page.getAttribute('meta[http-equiv="Content-Security-Policy"]', 'content');
  assert.match(csp, /default-src 'self'/);
  assert.match(csp, /script-src 'self' 'wasm-unsafe-eval'(;|$)/, 'no unsafe-eval, no inline scripts');
  // Use the page: a plan played, another environment and its policy, the chart and the map.
  const plan = await longPlan(page);
  await playToEnd(page, plan.steps);
  await page.evaluate(() => window.reachlab.setEnv('e2'));
  await page.evaluate(() => window.reachlab.showSuccessMap(true));
  await page.click('#vectors summary');
  await page.click('#copy-link');
  await page.waitForFunction(() => window.reachlab.successMap().done > 0);
  assert.deepEqual(await page.evaluate(() => window.__violations), [], 'nothing the page does breaks its CSP');
  const origin = new URL(server.url).origin;
  const foreign = requests.filter((url) => !url.startsWith('data:') && new URL(url).origin !== origin);
  console.log(`${requests.length} requests, all to ${origin}: ${[...new Set(requests.map((u) => new URL(u).pathname))].join(' ')}`);
  assert.deepEqual(foreign, [], 'every request is same-origin');
  assert.ok(requests.some((u) => u.endsWith('/policies/ur3/e2/ddpg/actor.bpk')));
  assert.deepEqual(errors, []);

  // The CSP is in force: a string evaluated as code, an inline script and a fetch elsewhere
  // are refused (and reported).
  // (Run from a timer: code evaluated by the test driver itself is exempt from the CSP.)
  const refused = await page.evaluate(
    () =>
      new Promise((resolve) =>
        setTimeout(async () => {
          const out = {};
          try {
            out.eval = String(eval('1 + 1'));
          } catch (error) {
            out.eval = error.name;
          }
          try {
            out.fn = String(new Function('return 2')());
          } catch (error) {
            out.fn = error.name;
          }
          try {
            await fetch('http://192.0.2.1/x');
            out.fetch = 'fetched';
          } catch (error) {
            out.fetch = error.name;
          }
          const script = document.createElement('script');
          script.textContent = 'window.__inline = true';
          document.body.append(script);
          out.inline = window.__inline === true;
          await new Promise((done) => setTimeout(done, 100));
          out.violations = window.__violations.length;
          resolve(out);
        }, 0),
      ),
  );
  console.log(refused);
  assert.deepEqual(refused, { eval: 'EvalError', fn: 'EvalError', fetch: 'TypeError', inline: false, violations: 4 });
  assert.ok(!requests.some((u) => u.includes('192.0.2.1')), 'the blocked fetch never left');
  await context.close();
});

test('once loaded, the page works offline: a reload with the network gone starts and plays a policy loaded before', async () => {
  const worker = fs.readFileSync(path.join(siteDir, 'sw.js'), 'utf8');
  assert.ok(!worker.includes('__REACHLAB_BUILD__'), 'build-web wrote the build into the cache name');
  // A server of its own, to take away.
  const own = await serveSite();
  const context = await browser.newContext({ viewport: { width: 1280, height: 800 } });
  const page = await context.newPage();
  await page.goto(`${own.url}?robot=ur3&env=e1`);
  await page.waitForFunction(() => window.reachlab?.state().policyStatus === 'ready', null, { timeout: 30_000 });
  await page.evaluate(() => window.reachlab.setPolicy('sac'));
  // The worker has cached the page, the module and both policies fetched, each whole: its
  // cached body as long as the file served.
  const wanted = ['', 'main.js', 'playground.js', 'playground_bg.wasm', 'style.css', 'policies/manifest.json',
    'policies/ur3/e1/td3/policy.json', 'policies/ur3/e1/td3/actor.bpk', 'policies/ur3/e1/sac/policy.json',
    'policies/ur3/e1/sac/actor.bpk'].map((w) => [w, fs.statSync(path.join(siteDir, w || 'index.html')).size]);
  // Polled from here: `waitForFunction` takes a predicate's promise for a truthy answer
  // (microsoft/playwright#29132), which let this test go offline before the cache was full.
  const missing = async () =>
    page.evaluate(async (wanted) => {
      const names = (await caches.keys()).filter((n) => n.startsWith('reachlab-'));
      if (names.length !== 1) return `${names.length} caches`;
      const cache = await caches.open(names[0]);
      const gone = [];
      for (const [w, size] of wanted) {
        const cached = await cache.match(new URL(w, location.href.split('?')[0]).href);
        if (!cached || (await cached.arrayBuffer()).byteLength !== size) gone.push(w || '/');
      }
      return gone.length ? `not cached whole: ${gone.join(', ')}` : null;
    }, wanted);
  const deadline = Date.now() + 30_000;
  for (let left = await missing(); left !== null; left = await missing()) {
    assert.ok(Date.now() < deadline, `the worker did not cache the page in 30 s: ${left}`);
    await new Promise((resolve) => setTimeout(resolve, 250));
  }
  const cacheName = await page.evaluate(async () => (await caches.keys()).find((n) => n.startsWith('reachlab-')));
  console.log(`cached in ${cacheName}`);
  assert.match(cacheName, /^reachlab-[0-9a-f]{16}$/);

  await context.setOffline(true);
  await own.close();
  await page.goto(`${own.url}?robot=ur3&env=e1&algo=sac&mode=policy`);
  await page.waitForFunction(() => window.reachlab?.state().frames > 0, null, { timeout: 30_000 });
  const s = await settled(page);
  assert.equal(s.policy, 'ur3/e1/sac', `offline: ${s.policyMessage}`);
  assert.equal(s.policyStatus, 'ready');
  const plan = await longPlan(page);
  const done = await playToEnd(page, plan.steps);
  assert.ok(done.distance < 0.01, `played offline to ${done.distance} m from the target`);
  assert.equal((await message(page)).visible, false);
  await context.close();
});
