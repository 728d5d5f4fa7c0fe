// Training in the tab (the Train panel, web/train.js and its Web Worker): the fast preset trains
// the UR3 in E1 while the page draws, the page plans with the actor as it learns, the download
// loads natively in `train eval` (REACHLAB_TRAIN_BIN, which `cargo xtask e2e` sets), a reload
// mid-run resumes from IndexedDB, and runs that cannot train, a non-finite loss and a full
// storage each stop with a visible message and keep the last good checkpoint.
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import fs from 'node:fs';
import path from 'node:path';
import { test } from 'node:test';

import { artifactsDir, backend, browser, openPage, server, useSiteAndBrowser } from './browser.mjs';

useSiteAndBrowser();

const trainBin = process.env.REACHLAB_TRAIN_BIN;

/** The Train panel's status and error lines, as a student sees them. */
const panel = (page) =>
  page.evaluate(() => ({
    status: document.getElementById('train-status').textContent,
    error: document.getElementById('train-error').hidden ? null : document.getElementById('train-error').textContent,
    state: document.getElementById('train-panel').dataset.state,
  }));

const status = (page) => page.evaluate(() => window.reachlab.train.status());

/** The training worker of the page (it exists once a run has started). */
async function trainingWorker(page) {
  for (let i = 0; i < 100; i += 1) {
    const worker = page.workers().find((w) => w.url().endsWith('train-worker.js'));
    if (worker) return worker;
    await page.waitForTimeout(100);
  }
  throw new Error('no training worker');
}

test('the fast preset trains the UR3 in the tab, plans live, and its download passes `train eval`', { timeout: 600_000 }, async () => {
  const { page, context, errors } = await openPage(browser, server.url, '?robot=ur3&env=e1&mode=policy');
  await page.evaluate(() => window.reachlab.train.forget());
  await page.evaluate(() => document.getElementById('train-panel').setAttribute('open', ''));
  await page.evaluate(() => window.reachlab.train.start({ algo: 'td3', preset: 'fast', seed: 0 }));
  const framesAtStart = (await page.evaluate(() => window.reachlab.state())).frames;
  // The curve climbs past 0.9 (the last 100 episodes, exploration noise included).
  const climbing = await page.evaluate(() =>
    window.reachlab.train.until((s) => s.points.some((p) => p.success_rate >= 0.9), 400_000),
  );
  assert.equal(climbing.state, 'running');
  // The page plans with the actor as it learns.
  assert.ok(climbing.policies >= 1, 'the worker sent the actor');
  const shown = await page.evaluate(() => window.reachlab.state());
  assert.equal(shown.policy, 'trained in this tab');
  assert.ok(shown.frames > framesAtStart, 'the page kept drawing while it trained');
  const done = await page.evaluate(() => window.reachlab.train.until((s) => s.state === 'finished', 400_000));
  assert.equal(done.progress.timesteps, 12_000);
  assert.ok(done.evaluation.metrics.success_rate >= 0.95, JSON.stringify(done.evaluation));
  const text = (await panel(page)).status;
  assert.match(text, /^Finished: 12,000 \/ 12,000 steps/);
  assert.match(text, /greedy on 100 seeded targets/);
  console.log(
    `${backend}: fast preset, UR3 E1, seed 0: 12,000 steps in ${(done.elapsedMs / 1000).toFixed(1)} s in the tab ` +
      `(${Math.round(done.stepsPerSecond)} steps/s); greedy ${done.evaluation.metrics.success_rate} on 100 targets, ` +
      `${(1000 * done.evaluation.metrics.mean_abs_position_error).toFixed(2)} mm`,
  );
  await page.screenshot({ path: path.join(artifactsDir, `train-${backend}.png`) });
  // The panel with its live curve (the README's picture: REACHLAB_UPDATE_TRAIN_SCREENSHOT=<path>).
  const shot = process.env.REACHLAB_UPDATE_TRAIN_SCREENSHOT;
  await page.locator('#train-panel').screenshot({
    path: shot && backend === 'webgl2' ? shot : path.join(artifactsDir, `train-panel-${backend}.png`),
  });

  // Download: the same files as pretrained/, in a zip that `train eval` reads.
  const [download] = await Promise.all([page.waitForEvent('download'), page.click('#train-download')]);
  assert.equal(download.suggestedFilename(), 'reachlab-ur3-e1-td3-fast-seed0-12000.zip');
  const zip = path.join(artifactsDir, `trained-${backend}.zip`);
  await download.saveAs(zip);
  assert.ok(fs.statSync(zip).size > 1000);
  if (trainBin) {
    const out = JSON.parse(
      execFileSync(trainBin, ['eval', zip, '--episodes', '20', '--seed', '1000', '--json'], { encoding: 'utf8' }),
    );
    assert.ok(out.success_rate >= 0.95, `train eval of the download: ${JSON.stringify(out)}`);
    // The same 20 targets in the page give the same figures (the first 20 of its 100).
    const inPage = await page.evaluate(() => window.reachlab.runEpisodes(20, 1000));
    assert.equal(inPage.successRate, out.success_rate);
    assert.equal(inPage.meanEpisodeLength, out.mean_episode_length);
  } else {
    console.log('REACHLAB_TRAIN_BIN is not set: the download was not checked with `train eval`');
  }
  // Dropped back onto the page (after another policy was chosen), the zip plays as its two files.
  await page.evaluate(() => window.reachlab.setPolicy('td3'));
  const dropped = await page.evaluate(async (bytes) => {
    const file = new File([new Uint8Array(bytes)], 'reachlab-ur3-e1-td3-fast-seed0-12000.zip');
    await window.reachlab.dropFiles([{ path: file.name, file }]);
    return window.reachlab.state();
  }, [...fs.readFileSync(zip)]);
  assert.equal(dropped.policy, 'dropped: reachlab-ur3-e1-td3-fast-seed0-12000.zip + ');
  assert.equal(dropped.policyStatus, 'ready');
  assert.deepEqual(errors, []);
  await context.close();
});

test('a reload mid-run resumes from the checkpoint the tab kept', { timeout: 300_000 }, async () => {
  const { page, context } = await openPage(browser, server.url, '?robot=ur3&env=e1');
  await page.evaluate(() => window.reachlab.train.forget());
  await page.evaluate(() =>
    window.reachlab.train.start({ algo: 'td3', preset: 'fast', seed: 1, overrides: { total_timesteps: 3000 }, saveEveryMs: 1500 }),
  );
  const saved = await page.evaluate(async () => {
    await window.reachlab.train.until((s) => s.saved && s.saved.timesteps > 0, 120_000);
    return window.reachlab.train.saved();
  });
  assert.equal(saved.kind, 'checkpoint');
  assert.ok(saved.timesteps > 0 && saved.timesteps < 3000, JSON.stringify(saved));

  // Closing the tab (a reload) loses what came after the checkpoint, nothing before it.
  await page.reload();
  await page.waitForFunction(() => window.reachlab?.state().frames > 0);
  await page.waitForFunction(() => window.reachlab.train.status().saved != null);
  await page.evaluate(() => document.getElementById('train-panel').setAttribute('open', ''));
  const offered = await panel(page);
  assert.match(offered.status, /A saved run \(ur3 e1 td3, fast, [\d,]+ steps\): Resume continues it/);
  const kept = await page.evaluate(() => window.reachlab.train.saved());
  assert.ok(kept.timesteps >= saved.timesteps, `${kept.timesteps} < ${saved.timesteps}`);
  await page.click('#train-resume');
  const resumed = await page.evaluate(() => window.reachlab.train.until((s) => s.progress != null, 60_000));
  assert.ok(resumed.progress.timesteps >= kept.timesteps, JSON.stringify(resumed.progress));
  assert.ok(resumed.progress.timesteps < 3000);
  const done = await page.evaluate(() => window.reachlab.train.until((s) => s.state === 'finished', 240_000));
  assert.equal(done.progress.timesteps, 3000);
  assert.equal(done.spec.seed, 1);
  assert.equal((await page.evaluate(() => window.reachlab.train.saved())).kind, 'finished');
  await context.close();
});

test('runs that cannot train, a non-finite loss and a full storage stop with a message and keep the last checkpoint', { timeout: 300_000 }, async () => {
  const { page, context } = await openPage(browser, server.url, '?robot=ur3&env=e1');
  await page.evaluate(() => window.reachlab.train.forget());
  // Overrides that cannot train: refused before any step, with the key named.
  for (const [overrides, key] of [
    [{ learning_rate: 0 }, 'learning_rate'],
    [{ batch_size: -5 }, 'batch_size'],
  ]) {
    await page.evaluate((o) => window.reachlab.train.start({ preset: 'fast', overrides: o }), overrides);
    await page.waitForFunction(() => window.reachlab.train.status().error != null);
    const p = await panel(page);
    assert.match(p.error, new RegExp(`The run cannot start: .*${key}`, 's'));
    assert.equal((await status(page)).state, 'idle');
  }

  // A non-finite loss: the learner refuses the update, the run stops, the checkpoint taken
  // before it stays the run's last good state.
  // (Paused at once: before learning starts a slice takes milliseconds, so the pause lands
  // after the first slice, well before step 1,500.)
  await page.evaluate(async () => {
    await window.reachlab.train.start({ preset: 'fast', overrides: { learning_rate: 1e30, learning_starts: 1500 } });
    await window.reachlab.train.pause();
  });
  const good = await page.evaluate(() =>
    window.reachlab.train.until((s) => s.state === 'paused' && s.saved?.timesteps > 0, 60_000),
  );
  await page.evaluate(() => window.reachlab.train.resume());
  const failed = await page.evaluate(() => window.reachlab.train.until((s) => s.state === 'failed', 120_000));
  assert.match(failed.error, /Training stopped: the critic loss is not finite/);
  assert.match((await panel(page)).error, /not finite/);
  assert.ok(good.saved.timesteps < 1500, JSON.stringify(good.saved));
  assert.equal((await page.evaluate(() => window.reachlab.train.saved())).timesteps, good.saved.timesteps);

  // A full storage: the save fails, training stops, the last checkpoint stays.
  await page.evaluate(() =>
    window.reachlab.train.start({ preset: 'fast', seed: 2, overrides: { total_timesteps: 20000 }, saveEveryMs: 1000 }),
  );
  const first = await page.evaluate(() => window.reachlab.train.until((s) => s.saved?.spec?.seed === 2, 60_000));
  const worker = await trainingWorker(page);
  await worker.evaluate(() => {
    IDBObjectStore.prototype.put = function put() {
      throw new DOMException('The quota has been exceeded.', 'QuotaExceededError');
    };
  });
  const stopped = await page.evaluate(() => window.reachlab.train.until((s) => s.state === 'stopped', 60_000));
  assert.match(stopped.error, /could not be saved in this browser \(QuotaExceededError: The quota has been exceeded\.\); training stopped, the last saved checkpoint is kept/);
  const kept = await page.evaluate(() => window.reachlab.train.saved());
  assert.equal(kept.spec.seed, 2);
  assert.ok(kept.timesteps >= first.saved.timesteps && kept.timesteps < stopped.progress.timesteps + 1);
  // The page still draws and plans.
  const s = await page.evaluate(() => window.reachlab.state());
  assert.ok(s.frames > 0);
  await context.close();
});

test('a robot dropped onto the page trains in the tab, and its download carries the robot', { timeout: 300_000 }, async () => {
  const { page, context } = await openPage(browser, server.url, '?robot=ur3&env=e1');
  await page.evaluate(() => window.reachlab.train.forget());
  const urdf = fs.readFileSync(path.join(path.dirname(new URL(import.meta.url).pathname), '../robots/panda/panda.urdf'));
  const loaded = await page.evaluate(async (bytes) => {
    const r = await window.reachlab.loadRobotFiles([{ name: 'panda/panda.urdf', bytes: new Uint8Array(bytes) }], { tip: 'panda_hand_tcp' });
    return r.status;
  }, [...urdf]);
  assert.equal(loaded, 'loaded');
  const robot = (await page.evaluate(() => window.reachlab.state())).robot;
  assert.equal((await page.evaluate(() => window.reachlab.droppedRobotTexts())).robot, robot);
  await page.evaluate(() => window.reachlab.train.start({ preset: 'fast', seed: 0, overrides: { total_timesteps: 600 } }));
  const done = await page.evaluate(() => window.reachlab.train.until((s) => s.state === 'finished' || s.error, 240_000));
  assert.equal(done.error, null);
  assert.equal(done.spec.env.robot, robot);
  assert.equal(done.progress.timesteps, 600);
  assert.equal((await page.evaluate(() => window.reachlab.state())).policy, 'trained in this tab');
  const [download] = await Promise.all([page.waitForEvent('download'), page.evaluate(() => window.reachlab.train.download())]);
  const zip = path.join(artifactsDir, `trained-panda-${backend}.zip`);
  await download.saveAs(zip);
  if (trainBin) {
    const out = JSON.parse(execFileSync(trainBin, ['eval', zip, '--episodes', '5', '--seed', '1000', '--json'], { encoding: 'utf8' }));
    assert.equal(out.episodes, 5, JSON.stringify(out));
  }
  await context.close();
});