// The training worker: a module Web Worker with the training module (trainer.js and its wasm,
// crates/train-web, a bundle of its own: the page does not load it until a run starts). It
// trains a `TrainWorker` (crates/train-web/src/worker.rs) in slices of about 50 ms,
// reads its messages between slices, and posts progress, the curve and, every few seconds, the
// current actor to the page (web/train.js). The run is kept in IndexedDB (`reachlab-training`):
// a checkpoint every few seconds and at every pause, the finished policy at the end, so closing
// the tab loses nothing that was saved and Resume continues after a reload.
//
// Messages in:  { type: 'start', spec, robot?: { urdf, toml }, saveEveryMs?, evaluateEvery? }, { type: 'pause' }, { type: 'resume' }, { type: 'stop' },
//               { type: 'saved' } (what IndexedDB holds), { type: 'forget' }, { type: 'download' }
// Messages out: { type: 'ready' }, { type: 'progress', state, progress, points, stepsPerSecond },
//               { type: 'policy', json, weights }, { type: 'saved', run }, { type: 'evaluation', evaluation, trainingMs },
//               { type: 'download', name, bytes }, { type: 'error', message, state }
import init, { TrainWorker, policyZipOf, downloadNameOf } from './trainer.js';

const DB_NAME = 'reachlab-training';
const STORE = 'runs';
const KEY = 'current';
const SUMMARY_KEY = 'current-summary';
/** A slice of training lasts about this long before messages are read. */
const SLICE_MS = 50;
/** The page gets the current actor this often. */
const POLICY_EVERY_MS = 3000;
/** The run is checkpointed this often by default (and at every pause and at the end). */
let saveEveryMs = 10000;

let trainer = null;
/** The dropped robot's texts `{ urdf, toml }` of the run, or null (a built-in robot). */
let robot = null;
/** A finished run restored from IndexedDB (its policy and curve; no trainer). */
let restored = null;
/** 'idle' | 'running' | 'paused' | 'finished' | 'stopped' | 'failed' */
let state = 'idle';
let pointsSent = 0;
let steps = 64;
let lastPolicy = 0;
let lastSave = 0;
let rate = { steps: 0, ms: 0 };
/** Evaluate greedily every this many steps (0: only at the end), for `cargo xtask bench-web`. */
let evaluateEvery = 0;
let nextEvaluation = 0;

const ready = init();

function post(message, transfer) {
  self.postMessage(message, transfer ?? []);
}

function fail(error, where) {
  state = 'failed';
  const message = `${where}: ${error?.message ?? error}`;
  post({ type: 'error', message, state });
}

// ---- IndexedDB ----

function openDb() {
  return new Promise((resolve, reject) => {
    const request = indexedDB.open(DB_NAME, 1);
    request.onupgradeneeded = () => request.result.createObjectStore(STORE);
    request.onsuccess = () => resolve(request.result);
    request.onerror = () => reject(request.error);
  });
}

async function withStore(mode, body) {
  const db = await openDb();
  try {
    return await new Promise((resolve, reject) => {
      const tx = db.transaction(STORE, mode);
      let result;
      try {
        result = body(tx.objectStore(STORE));
      } catch (error) {
        reject(error);
        return;
      }
      tx.oncomplete = () => resolve(result?.result);
      tx.onabort = () => reject(tx.error ?? new Error('the transaction was aborted'));
      tx.onerror = () => reject(tx.error);
    });
  } finally {
    db.close();
  }
}

/**
 * Keeps `record` as the run, and its summary under `SUMMARY_KEY` (what the page reads without
 * starting this worker), in one transaction: a quota error (or any other) rejects, and the last
 * record and summary stay.
 */
const save = (record) =>
  withStore('readwrite', (store) => {
    store.put(record, KEY);
    return store.put(summary(record), SUMMARY_KEY);
  });
const load = () => withStore('readonly', (store) => store.get(KEY));
const forget = () =>
  withStore('readwrite', (store) => {
    store.delete(KEY);
    return store.delete(SUMMARY_KEY);
  });

function summary(record) {
  if (!record) return null;
  return {
    kind: record.kind,
    spec: record.spec,
    timesteps: record.progress?.timesteps ?? 0,
    total: record.progress?.total_timesteps ?? 0,
    savedAt: record.savedAt,
  };
}

async function checkpoint() {
  const progress = JSON.parse(trainer.progress());
  const record = {
    kind: progress.finished ? 'finished' : 'checkpoint',
    spec: JSON.parse(trainer.spec()),
    robot,
    progress,
    savedAt: Date.now(),
  };
  if (progress.finished) {
    // A run that ended mid-episode has nothing left to resume: keep its policy and curve.
    const files = trainer.policyFiles();
    record.policy = { json: files.json, weights: files.weights };
    record.curve = JSON.parse(trainer.curve(0));
  } else {
    record.blob = trainer.toBytes();
  }
  await save(record);
  lastSave = performance.now();
  post({ type: 'saved', run: summary(record) });
}

// ---- training ----

function sendProgress(extra) {
  const points = JSON.parse(trainer.curve(pointsSent));
  pointsSent += points.length;
  post({
    type: 'progress',
    state,
    progress: JSON.parse(trainer.progress()),
    points,
    stepsPerSecond: rate.ms > 0 ? (1000 * rate.steps) / rate.ms : null,
    ...extra,
  });
}

function sendPolicy() {
  const files = trainer.policyFiles();
  post({ type: 'policy', json: files.json, weights: files.weights }, [files.weights.buffer]);
  lastPolicy = performance.now();
}

const yieldToMessages = () => new Promise((resolve) => setTimeout(resolve, 0));

async function loop() {
  while (state === 'running') {
    const t0 = performance.now();
    let taken;
    try {
      taken = trainer.run(steps);
    } catch (error) {
      // A non-finite loss (or any failure): nothing was updated with it; the checkpoint saved
      // before it stays the run's last good state.
      fail(error, 'Training stopped');
      sendProgress();
      return;
    }
    const ms = performance.now() - t0;
    rate.steps += taken;
    rate.ms += ms;
    // Aim each slice at SLICE_MS.
    if (ms > 0) steps = Math.max(8, Math.min(4096, Math.round((steps * SLICE_MS) / ms)));
    const progress = JSON.parse(trainer.progress());
    if (evaluateEvery > 0 && progress.timesteps >= nextEvaluation && !progress.finished) {
      // Not counted as training time: `trainingMs` is the time in `run` alone.
      const evaluation = JSON.parse(trainer.evaluate());
      post({ type: 'evaluation', evaluation, trainingMs: rate.ms });
      nextEvaluation = progress.timesteps + evaluateEvery;
    }
    if (progress.finished) {
      state = 'finished';
      await finish();
      return;
    }
    sendProgress();
    const now = performance.now();
    if (now - lastPolicy > POLICY_EVERY_MS) sendPolicy();
    if (now - lastSave > saveEveryMs) {
      try {
        await checkpoint();
      } catch (error) {
        state = 'stopped';
        post({
          type: 'error',
          message: `The run could not be saved in this browser (${error?.name ?? 'Error'}: ${error?.message ?? error}); training stopped, the last saved checkpoint is kept`,
          state,
        });
        sendProgress();
        return;
      }
    }
    await yieldToMessages();
  }
}

/** The end of a run: the paper's test on 100 seeded targets, the policy, the saved record. */
async function finish() {
  let evaluation = null;
  try {
    evaluation = JSON.parse(trainer.evaluate());
    post({ type: 'evaluation', evaluation, trainingMs: rate.ms });
  } catch (error) {
    fail(error, 'The evaluation failed');
  }
  sendPolicy();
  sendProgress({ evaluation });
  try {
    await checkpoint();
  } catch (error) {
    post({
      type: 'error',
      message: `The finished policy could not be saved in this browser (${error?.message ?? error}); download it`,
      state,
    });
  }
}

function start(spec, dropped) {
  trainer?.free();
  trainer = null;
  restored = null;
  robot = dropped ?? null;
  pointsSent = 0;
  rate = { steps: 0, ms: 0 };
  try {
    trainer = new TrainWorker(JSON.stringify(spec), robot?.urdf, robot?.toml);
  } catch (error) {
    state = 'idle';
    post({ type: 'error', message: `The run cannot start: ${error?.message ?? error}`, state });
    return;
  }
  state = 'running';
  lastPolicy = lastSave = performance.now();
  loop();
}

async function resume() {
  if (trainer && (state === 'paused' || state === 'stopped')) {
    state = 'running';
    loop();
    return;
  }
  if (trainer) return;
  const record = await load();
  if (!record) {
    post({ type: 'error', message: 'There is no saved run to resume', state });
    return;
  }
  if (record.kind === 'finished') {
    state = 'finished';
    restored = record;
    post({ type: 'policy', json: record.policy.json, weights: record.policy.weights });
    post({
      type: 'progress',
      state,
      progress: record.progress,
      points: record.curve,
      restored: true,
    });
    return;
  }
  try {
    robot = record.robot ?? null;
    trainer = TrainWorker.fromBytes(record.blob, robot?.urdf, robot?.toml);
  } catch (error) {
    post({ type: 'error', message: `The saved run cannot be resumed: ${error?.message ?? error}`, state });
    return;
  }
  pointsSent = 0;
  rate = { steps: 0, ms: 0 };
  state = 'running';
  lastPolicy = lastSave = performance.now();
  sendProgress({ restored: true });
  sendPolicy();
  loop();
}

/**
 * Pause and Stop: the loop returns at its next check (the run is at an episode boundary between
 * slices); the page gets the progress and the actor, and the run is checkpointed.
 */
async function halt(next) {
  state = next;
  await yieldToMessages();
  sendProgress();
  sendPolicy();
  try {
    await checkpoint();
  } catch (error) {
    post({ type: 'error', message: `The run could not be saved (${error?.message ?? error})`, state });
  }
}

self.onmessage = async (event) => {
  const message = event.data ?? {};
  try {
    await ready;
  } catch (error) {
    fail(error, 'The module could not start in the worker');
    return;
  }
  try {
    switch (message.type) {
      case 'start':
        if (Number.isFinite(message.saveEveryMs) && message.saveEveryMs > 0) saveEveryMs = message.saveEveryMs;
        evaluateEvery = Number.isInteger(message.evaluateEvery) && message.evaluateEvery > 0 ? message.evaluateEvery : 0;
        nextEvaluation = evaluateEvery;
        start(message.spec, message.robot);
        break;
      case 'pause':
        if (state !== 'running') break;
        await halt('paused');
        break;
      case 'resume':
        await resume();
        break;
      case 'stop':
        if (!trainer || state === 'finished') break;
        await halt('stopped');
        break;
      case 'saved':
        post({ type: 'saved', run: summary(await load()) });
        break;
      case 'forget':
        await forget();
        post({ type: 'saved', run: null });
        break;
      case 'download': {
        if (trainer) {
          const bytes = trainer.policyZip();
          post({ type: 'download', name: trainer.downloadName(), bytes }, [bytes.buffer]);
        } else if (restored) {
          const bytes = policyZipOf(
            restored.policy.json,
            restored.policy.weights,
            restored.robot?.urdf,
            restored.robot?.toml,
          );
          const name = downloadNameOf(JSON.stringify(restored.spec), restored.progress.timesteps);
          post({ type: 'download', name, bytes }, [bytes.buffer]);
        } else {
          post({ type: 'error', message: 'Nothing to download: no run in this tab', state });
        }
        break;
      }
      default:
        post({ type: 'error', message: `unknown message ${JSON.stringify(message.type)}`, state });
    }
  } catch (error) {
    post({ type: 'error', message: error?.message ?? String(error), state });
  }
};

ready.then(
  () => post({ type: 'ready' }),
  (error) => fail(error, 'The module could not start in the worker'),
);
