// End-to-end tests of a robot of one's own in the page (issue 13): the test mesh arm's folder
// dropped onto the page (as a folder, or zipped as one file) is derived and shown, and IK
// reaches a dragged target; a missing mesh is listed and dropping it completes the robot; bad
// URDFs give a message and the robot shown stays. Also measures the derivation in wasm for the six robots and the test robots.
//
//   REACHLAB_E2E_BACKEND=webgl2|webgpu node --test urdf.test.mjs
//
// Writes artifacts/derive-wasm-<backend>.json (derivation times, the mesh arm's drop size).
import assert from 'node:assert/strict';
import fs from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';
import { test } from 'node:test';

import { artifactsDir, backend, browser, message, openPage, server, state, useSiteAndBrowser } from './browser.mjs';

const repo = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../..');

useSiteAndBrowser();

/** Every file under `dir` (relative to the repository), `{ path, bytes: number[] }`, the paths
 * starting with the folder's own name (as a dropped folder gives them). */
function folder(dir) {
  const root = path.join(repo, dir);
  const base = path.basename(root);
  const out = [];
  const walk = (abs, rel) => {
    for (const name of fs.readdirSync(abs).sort()) {
      const a = path.join(abs, name);
      const r = `${rel}/${name}`;
      if (fs.statSync(a).isDirectory()) walk(a, r);
      else out.push({ path: r, bytes: [...fs.readFileSync(a)] });
    }
  };
  walk(root, base);
  return out;
}

/** One file of the repository as `{ name, bytes }`. */
const file = (rel, name = path.basename(rel)) => ({
  name,
  bytes: [...fs.readFileSync(path.join(repo, rel))],
});

/**
 * Drops `files` (`{ path, bytes }`) onto the canvas as one dropped folder: a `drop` event whose
 * DataTransfer item is a directory entry (`webkitGetAsEntry`, as Chromium gives a dropped
 * folder), walked by `web/main.js`.
 */
function dropFolder(page, files) {
  return page.evaluate((files) => {
    const dirs = new Map();
    const dir = (p) => {
      if (!dirs.has(p)) {
        const children = [];
        let read = false;
        const entry = {
          isFile: false,
          isDirectory: true,
          fullPath: `/${p}`,
          name: p.split('/').pop(),
          createReader: () => ({
            readEntries: (ok) => {
              const batch = read ? [] : children;
              read = true;
              setTimeout(() => ok(batch));
            },
          }),
        };
        dirs.set(p, { entry, children });
        const parent = p.includes('/') ? p.slice(0, p.lastIndexOf('/')) : null;
        if (parent) dir(parent).children.push(entry);
      }
      return dirs.get(p);
    };
    let top;
    for (const f of files) {
      const parent = f.path.slice(0, f.path.lastIndexOf('/'));
      const name = f.path.split('/').pop();
      const blob = new File([new Uint8Array(f.bytes)], name);
      dir(parent).children.push({
        isFile: true,
        isDirectory: false,
        fullPath: `/${f.path}`,
        name,
        file: (ok) => setTimeout(() => ok(blob)),
      });
      top ??= f.path.split('/')[0];
    }
    const transfer = {
      items: [{ kind: 'file', webkitGetAsEntry: () => dir(top).entry }],
      files: [],
    };
    const drop = new Event('drop', { bubbles: true, cancelable: true });
    Object.defineProperty(drop, 'dataTransfer', { value: transfer });
    return document.getElementById('playground-canvas').dispatchEvent(drop);
  }, files);
}

/** Drops loose files (`{ name, bytes }`) onto the canvas with a real DataTransfer. */
function dropLoose(page, files) {
  return page.evaluate((files) => {
    const transfer = new DataTransfer();
    for (const f of files) transfer.items.add(new File([new Uint8Array(f.bytes)], f.name));
    const init = { dataTransfer: transfer, bubbles: true, cancelable: true };
    const canvas = document.getElementById('playground-canvas');
    canvas.dispatchEvent(new DragEvent('dragover', init));
    return canvas.dispatchEvent(new DragEvent('drop', init));
  }, files);
}

/** `reachlab.loadRobotFiles(files, options)` in the page; `{ ok, value | error }`. */
const loadRobot = (page, files, options) =>
  page.evaluate(
    async ([files, options]) => {
      try {
        const list = files.map((f) => ({ name: f.name, bytes: new Uint8Array(f.bytes) }));
        return { ok: true, value: await window.reachlab.loadRobotFiles(list, options) };
      } catch (error) {
        return { ok: false, error: error.message };
      }
    },
    [files, options],
  );

/** CRC-32 (IEEE), for the zip below. */
function crc32(bytes) {
  let c = ~0;
  for (const b of bytes) {
    c ^= b;
    for (let k = 0; k < 8; k++) c = (c >>> 1) ^ (0xedb88320 & -(c & 1));
  }
  return ~c >>> 0;
}

/** A zip (stored entries, no compression) of `files` (`{ path, bytes }`), as `number[]`: what
 * a user makes of a robot's folder with any archiver. */
function zipOf(files) {
  const u16 = (v) => [v & 0xff, (v >>> 8) & 0xff];
  const u32 = (v) => [v & 0xff, (v >>> 8) & 0xff, (v >>> 16) & 0xff, (v >>> 24) & 0xff];
  const local = [];
  const central = [];
  for (const f of files) {
    const name = [...Buffer.from(f.path)];
    const crc = crc32(f.bytes);
    // version, flags, method (stored), time, date, crc, sizes, name length, extra length
    const common = [
      ...u16(20), ...u16(0), ...u16(0), ...u16(0), ...u16(0),
      ...u32(crc), ...u32(f.bytes.length), ...u32(f.bytes.length), ...u16(name.length), ...u16(0),
    ];
    // made by, common, comment length, disk, internal and external attributes, local offset
    central.push(
      ...u32(0x02014b50), ...u16(20), ...common,
      ...u16(0), ...u16(0), ...u16(0), ...u32(0), ...u32(local.length), ...name,
    );
    local.push(...u32(0x04034b50), ...common, ...name, ...f.bytes);
  }
  const end = [
    ...u32(0x06054b50), ...u16(0), ...u16(0), ...u16(files.length), ...u16(files.length),
    ...u32(central.length), ...u32(local.length), ...u16(0),
  ];
  return [...local, ...central, ...end];
}

/** Drags with the mouse from canvas pixel `from` to `to` in small steps. */
async function drag(page, from, to) {
  const box = await page.locator('#playground-canvas').boundingBox();
  await page.mouse.move(box.x + from[0], box.y + from[1]);
  await page.mouse.down();
  for (let k = 1; k <= 10; k++) {
    const t = k / 10;
    await page.mouse.move(box.x + from[0] + t * (to[0] - from[0]), box.y + from[1] + t * (to[1] - from[1]));
  }
  await page.mouse.up();
}

test('a dropped robot folder is derived and shown, and IK reaches a dragged target', async () => {
  const { page, context, errors } = await openPage(browser, server.url, '?robot=ur3&mode=ik');
  const meshArm = folder('tests/robots/mesh_arm');
  assert.equal(meshArm.length, 8, 'the URDF and its seven meshes');
  const handled = await dropFolder(page, meshArm);
  assert.equal(handled, false, 'the page takes the drop');
  await page.waitForFunction(() => window.reachlab.state().droppedRobot, null, { timeout: 60_000 });
  let s = await state(page);
  assert.equal(s.robot, 'mesh_arm');
  assert.equal(s.joints.length, 6);
  assert.equal(s.showColliders, true, 'the derived boxes are shown');
  assert.equal(s.ik, 'reached');
  assert.ok((await page.locator('#robot option:checked').textContent()).includes('(dropped)'));
  // Drag the target handle a little: IK follows and reaches it.
  const before = s.target;
  await drag(page, s.targetScreen, [s.targetScreen[0] + 25, s.targetScreen[1] - 15]);
  s = await state(page);
  assert.notDeepEqual(s.target, before, 'the target moved');
  assert.equal(s.ik, 'reached', s.status);
  assert.ok(s.distance < 1e-3, `distance ${s.distance}`);
  // A scripted target: reached too.
  s = await page.evaluate((t) => window.reachlab.setTarget(t), [before[0], before[1] + 0.02, before[2]]);
  assert.equal(s.ik, 'reached', s.status);
  // E1 is the scene (no policy ships for it); switching back to a picker robot works.
  assert.equal(s.env, 'e1');
  assert.equal(s.policy, null);
  s = await page.evaluate(() => window.reachlab.setRobot('ur3'));
  assert.equal(s.droppedRobot, false);
  s = await page.evaluate(() => window.reachlab.setRobot('mesh_arm'));
  assert.equal(s.robot, 'mesh_arm', 'the picker keeps the dropped robot');
  assert.equal(s.droppedRobot, true);
  await page.screenshot({ path: path.join(artifactsDir, `urdf-mesh-arm-${backend}.png`) });
  assert.deepEqual(errors, []);
  await context.close();
});

test('a dropped zip of a robot folder is derived and shown as the folder is', async () => {
  const { page, context, errors } = await openPage(browser, server.url, '?robot=ur3&mode=ik');
  const zip = zipOf(folder('tests/robots/mesh_arm'));
  assert.equal(await dropLoose(page, [{ name: 'mesh_arm.zip', bytes: zip }]), false, 'the page takes the drop');
  await page.waitForFunction(() => window.reachlab.state().droppedRobot, null, { timeout: 60_000 });
  let s = await state(page);
  assert.equal(s.robot, 'mesh_arm');
  assert.equal(s.joints.length, 6);
  assert.equal(s.ik, 'reached');
  s = await page.evaluate((t) => window.reachlab.setTarget(t), [s.target[0], s.target[1] + 0.02, s.target[2]]);
  assert.equal(s.ik, 'reached', s.status);
  assert.deepEqual(errors, []);
  await context.close();
});

test('missing meshes are listed, and dropping them completes the robot', async () => {
  const { page, context, errors } = await openPage(browser, server.url, '?robot=ur3&mode=ik');
  const meshArm = folder('tests/robots/mesh_arm')
    .filter((f) => !f.path.endsWith('wrist_3_link.stl'))
    .map((f) => ({ name: f.path, bytes: f.bytes }));
  const r = await loadRobot(page, meshArm);
  assert.ok(r.ok, r.error);
  assert.equal(r.value.status, 'missing');
  assert.deepEqual(r.value.missing, ['package://mesh_arm/meshes/wrist_3_link.stl']);
  const m = await message(page);
  assert.ok(m.visible && m.text.includes('package://mesh_arm/meshes/wrist_3_link.stl'), m.text);
  let s = await state(page);
  assert.equal(s.robot, 'ur3', 'the robot shown stays meanwhile');
  // The missing file, dropped alone (no folder): found by its name.
  await dropLoose(page, [file('tests/robots/mesh_arm/meshes/wrist_3_link.stl')]);
  await page.waitForFunction(() => window.reachlab.state().droppedRobot, null, { timeout: 60_000 });
  s = await state(page);
  assert.equal(s.robot, 'mesh_arm');
  assert.equal((await message(page)).visible, false, 'the list is gone');
  assert.deepEqual(errors, []);
  await context.close();
});

test('bad robots give a message and the robot shown stays', async () => {
  const { page, context } = await openPage(browser, server.url, '?robot=ur3&mode=ik');
  const before = await state(page);
  const cases = [
    [file('tests/bad_robots/not_xml.urdf')],
    [file('tests/bad_robots/billion_laughs.urdf')],
    [file('tests/bad_robots/loop.urdf')],
    [file('tests/bad_robots/no_movable_joint.urdf')],
    [file('tests/bad_robots/truncated_mesh.urdf'), file('tests/bad_robots/truncated.stl', 'meshes/truncated.stl')],
    [file('tests/bad_robots/not_stl_bytes.urdf'), file('tests/bad_robots/png_named.stl', 'meshes/png_named.stl')],
    [file('tests/robots/panda/panda.urdf', 'a.urdf'), file('tests/robots/planar3/planar3.urdf', 'b.urdf')],
    [{ name: 'arm.zip', bytes: [...Buffer.from('PK not a zip')] }],
  ];
  for (const files of cases) {
    const r = await loadRobot(page, files);
    assert.equal(r.ok, false, `${files[0].name} was accepted`);
    const m = await message(page);
    assert.ok(m.visible, `${files[0].name}: no message`);
    assert.ok(m.text.includes('The robot shown stays'), m.text);
    assert.ok(m.text.includes(files[0].name), `the message names the file: ${m.text}`);
    const s = await state(page);
    assert.equal(s.robot, 'ur3');
    assert.deepEqual(s.joints, before.joints);
    assert.deepEqual(s.target, before.target);
  }
  // Over the caps: refused before any file is read.
  const many = Array.from({ length: 513 }, (_, k) => ({ name: `m${k}.stl`, bytes: [0] }));
  const r = await loadRobot(page, [file('tests/robots/planar3/planar3.urdf'), ...many]);
  assert.equal(r.ok, false);
  assert.ok(r.error.includes('at most 512 files'), r.error);
  // A bad URDF dropped onto the page: the same message.
  await dropLoose(page, [file('tests/bad_robots/not_xml.urdf')]);
  await page.waitForFunction(() => document.getElementById('message').textContent.includes('not_xml.urdf'));
  assert.equal((await state(page)).robot, 'ur3');
  await context.close();
});

test('derivation in wasm: the six robots and the test robots (figures for docs/benchmarks.md)', async () => {
  const { page, context, errors } = await openPage(browser, server.url, '?robot=ur3&mode=ik');
  const robots = [
    ['ur3', 'robots/ur3/ur3.urdf'],
    ['abb_irb_120', 'robots/abb_irb_120/abb_irb_120.urdf'],
    ['abb_irb_120_linear_axis', 'robots/abb_irb_120_linear_axis/abb_irb_120_linear_axis.urdf'],
    ['abb_irb_14000_left', 'robots/abb_irb_14000_left/abb_irb_14000_left.urdf'],
    ['abb_irb_14000_right', 'robots/abb_irb_14000_right/abb_irb_14000_right.urdf'],
    ['epson_ls3_b401s', 'robots/epson_ls3_b401s/epson_ls3_b401s.urdf'],
    ['panda', 'tests/robots/panda/panda.urdf', { tip: 'panda_hand_tcp' }],
    ['planar3', 'tests/robots/planar3/planar3.urdf'],
  ];
  const figures = {};
  for (const [id, urdf, options] of robots) {
    const r = await loadRobot(page, [file(urdf)], options);
    assert.ok(r.ok, `${id}: ${r.error}`);
    assert.equal(r.value.status, 'loaded', id);
    assert.equal(r.value.derived, true, id);
    figures[id] = { deriveMs: r.value.deriveMs, bytes: r.value.bytes };
  }
  const meshArm = folder('tests/robots/mesh_arm').map((f) => ({ name: f.path, bytes: f.bytes }));
  const r = await loadRobot(page, meshArm);
  assert.ok(r.ok, r.error);
  assert.equal(r.value.meshesDrawn, 7, 'the link meshes are drawn');
  figures.mesh_arm = { deriveMs: r.value.deriveMs, bytes: r.value.bytes, files: r.value.files };
  const out = path.join(artifactsDir, `derive-wasm-${backend}.json`);
  fs.writeFileSync(out, JSON.stringify(figures, null, 2));
  for (const [id, f] of Object.entries(figures)) {
    console.log(`derive in wasm (${backend}): ${id.padEnd(24)} ${f.deriveMs.toFixed(0).padStart(5)} ms, ${f.bytes} bytes dropped`);
  }
  assert.deepEqual(errors, []);
  await context.close();
});

test('an exported policy folder carrying robot/ loads its robot and plans for it', async () => {
  const { page, context, errors } = await openPage(browser, server.url, '?robot=abb_irb_120&mode=ik');
  // As `train export` writes a custom robot's policy: the UR3's files stand in for one.
  const entry = (rel, to) => ({ path: `my_run/${to}`, bytes: [...fs.readFileSync(path.join(repo, rel))] });
  const files = [
    entry('pretrained/ur3/e1/td3/policy.json', 'policy.json'),
    entry('pretrained/ur3/e1/td3/actor.bpk', 'actor.bpk'),
    entry('robots/ur3/ur3.urdf', 'robot/ur3.urdf'),
    entry('robots/ur3/reach.toml', 'robot/reach.toml'),
  ];
  await dropFolder(page, files);
  await page.waitForFunction(() => window.reachlab.state().policy?.startsWith('dropped'), null, {
    timeout: 60_000,
  });
  const s = await state(page);
  assert.equal(s.robot, 'ur3');
  assert.equal(s.droppedRobot, true);
  assert.equal(s.policyStatus, 'ready');
  assert.equal(s.mode, 'policy');
  const plan = await page.evaluate(() => window.reachlab.plan());
  assert.ok(plan.steps > 0, plan.summary);
  assert.deepEqual(errors, []);
  await context.close();
});
