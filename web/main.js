// Bootstrap of the reachlab playground: loads the wasm module, starts the app, and publishes
// its API as `window.reachlab` (documented in the README; `playground.d.ts` has the types).
//
//   reachlab.state()               -> { robot, backend, frames, joints, ee, target, ik, ... }
//   reachlab.setRobot('ur3')       -> state    (throws for an unknown id)
//   reachlab.setTarget([x, y, z])  -> state    (metres; clamped into the search box)
//   reachlab.setJoints([...])      -> state    (radians / metres, clamped to the limits)
//   reachlab.robots(), reset(), showColliders(bool), showRobot(bool),
//   setContinuous(bool), frameStats(), simulateGpuLoss(fallBack?), testPanic()
//   await reachlab.setEnv('e2'), setPolicy('ddpg'), setMode('policy' | 'ik')
//   reachlab.setObstacle([x, y, z]), plan(), play(), pause(), stepOnce(), setSpeed(x)
//   await reachlab.runEpisodes(n, seed) -> the paper's metrics, as `train eval` computes them
//   reachlab.startDemo(), stopDemo(), randomTarget(), showSuccessMap(bool, z), link()
//   await reachlab.loadRobotFiles([{ name, bytes }]) -> the robot derived, or the files missing
//   await reachlab.dropFiles([{ path, file }])       -> what a drop onto the page does
//   reachlab.loadTrainedPolicy(json, weights)        -> plays an actor trained in this tab
//   reachlab.train.start({ algo, her, preset, seed, overrides }), pause(), resume(), stop(),
//   download(), status(), until(predicate, ms)       -> training in the tab (web/train.js)
//
// After a panic the module has aborted: every call then throws an Error naming the panic (and
// a call in flight rejects) instead of calling into it; the page shows the panic and a reload
// button. Once loaded, the page also works offline (sw.js).
import init, { start } from './playground.js';
import { setupTraining } from './train.js';

const root = document.documentElement;
const message = document.getElementById('message');
const reload = document.getElementById('reload');
reload?.addEventListener('click', () => location.reload());

/** Shows an error over the canvas unless one is already shown (the first error explains). */
function showError(text) {
  console.error(text);
  if (reload) reload.hidden = false;
  if (!message || (!message.hidden && message.classList.contains('error'))) return;
  message.textContent = text;
  message.className = 'message error';
  message.hidden = false;
}

/** The panic's message once the module has crashed (its panic hook sets `data-crashed`). */
const crashed = () => root.dataset.crashed;

let onCrash;
/** Settles (rejects) once the module has crashed: calls in flight then fail, never hang. */
const crash = new Promise((_, reject) => {
  onCrash = reject;
});
crash.catch(() => {});

/** The module has crashed (`text`: the panic, or the trap that aborted it). */
function markCrashed(text) {
  if (!crashed()) root.dataset.crashed = text;
  root.dataset.stopped = '';
  if (reload) reload.hidden = false;
  onCrash(crashedError());
}
new MutationObserver(() => crashed() && markCrashed(crashed())).observe(root, {
  attributes: true,
  attributeFilter: ['data-crashed'],
});

const crashedError = () =>
  new Error(`The playground crashed (${crashed()}); reload the page to start again`);

/** `error` as a script sees it: a trap of the aborted module becomes the crash's Error. */
function rethrown(error) {
  if (error instanceof WebAssembly.RuntimeError) {
    markCrashed(error.message);
    return crashedError();
  }
  return crashed() ? crashedError() : error;
}

/** The API, guarded: after a crash every call throws instead of calling into the module. */
function guard(api) {
  return new Proxy(api, {
    get(target, key) {
      const value = Reflect.get(target, key);
      if (typeof value !== 'function') return value;
      return (...args) => {
        if (crashed()) throw crashedError();
        let out;
        try {
          out = value.apply(target, args);
        } catch (error) {
          throw rethrown(error);
        }
        if (!(out instanceof Promise)) return out;
        return Promise.race([out, crash]).catch((error) => {
          throw rethrown(error);
        });
      };
    },
  });
}

// A panic aborts the module; the calls after it fail with a RuntimeError. The panic hook has
// already put its message on the page; anything else that escapes lands here.
window.addEventListener('error', (event) => {
  if (event.error instanceof WebAssembly.RuntimeError) markCrashed(event.message);
  showError(`Unexpected error: ${event.message}`);
});
window.addEventListener('unhandledrejection', (event) => {
  if (event.reason instanceof WebAssembly.RuntimeError) markCrashed(event.reason.message);
  showError(`Unexpected error: ${event.reason?.message ?? event.reason}`);
});

/**
 * Offline use: registers sw.js (a network-first cache of what the page fetches). The page that
 * registers it is not yet controlled by it, so it sends the worker every same-origin URL it has
 * fetched and goes on fetching (the wasm, the policies chosen), for the worker to cache.
 */
async function keepOffline() {
  if (!('serviceWorker' in navigator)) return;
  try {
    await navigator.serviceWorker.register('sw.js');
    const { active } = await navigator.serviceWorker.ready;
    if (navigator.serviceWorker.controller || !active) return;
    const sameOrigin = (url) => {
      try {
        return new URL(url).origin === location.origin;
      } catch {
        return false;
      }
    };
    const send = (urls) => {
      const list = urls.filter(sameOrigin);
      if (list.length) active.postMessage({ type: 'cache', urls: list });
    };
    const page = new URL(location.href);
    page.search = '';
    page.hash = '';
    new PerformanceObserver((entries) => send(entries.getEntries().map((e) => e.name))).observe({
      type: 'resource',
    });
    send([page.href, ...performance.getEntriesByType('resource').map((e) => e.name)]);
  } catch (error) {
    console.warn('The playground will not work offline:', error);
  }
}

/** The most files a dropped folder is walked for (the module's caps are lower and say so). */
const MAX_WALKED_FILES = 4096;

/** Every file under a `FileSystemEntry` (a dropped folder), `{ path, file }`, depth first. */
async function walk(entry, out) {
  if (out.length > MAX_WALKED_FILES) return;
  if (entry.isFile) {
    const file = await new Promise((resolve, reject) => entry.file(resolve, reject));
    out.push({ path: entry.fullPath.replace(/^\/+/, ''), file });
  } else if (entry.isDirectory) {
    const reader = entry.createReader();
    // readEntries answers in batches until it answers none.
    for (;;) {
      const batch = await new Promise((resolve, reject) => reader.readEntries(resolve, reject));
      if (!batch.length) break;
      for (const child of batch) await walk(child, out);
    }
  }
}

/**
 * The dropped files with their paths: folders walked (`webkitGetAsEntry`), loose files by
 * name. The entries must be taken while the drop event is dispatched; walking comes after.
 */
function droppedFiles(transfer) {
  const items = [...(transfer?.items ?? [])].filter((item) => item.kind === 'file');
  const entries = items.map((item) => item.webkitGetAsEntry?.() ?? null);
  if (entries.length && entries.every(Boolean) && entries.some((e) => e.isDirectory)) {
    return (async () => {
      const out = [];
      for (const entry of entries) await walk(entry, out);
      return out;
    })();
  }
  return Promise.resolve([...(transfer?.files ?? [])].map((file) => ({ path: file.name, file })));
}

// Files dropped anywhere on the page (a policy's two files, or a robot's URDF with its meshes,
// a folder or a zip) go to the module, which checks them before reading any.
window.addEventListener(
  'drop',
  (event) => {
    event.preventDefault();
    event.stopPropagation();
    const files = droppedFiles(event.dataTransfer);
    files
      .then((list) => window.reachlab?.dropFiles(list))
      // The page shows why a drop was refused; a script awaiting it sees the rejection there.
      .catch((error) => console.warn('The drop was refused:', error?.message ?? error));
  },
  true,
);

try {
  await init(); // fetches playground_bg.wasm beside playground.js
  window.reachlab = guard(await start());
  window.reachlab.train = setupTraining(window.reachlab);
  root.dataset.ready = 'true';
  keepOffline();
} catch (error) {
  showError(`The playground could not start: ${error?.message ?? error}`);
  document.getElementById('status').textContent = 'Not running.';
}
