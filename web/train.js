// "Train a policy in this tab": the panel's controls, the live success-rate curve, and the
// training worker (web/train-worker.js) that trains while the page keeps drawing. Published as
// `window.reachlab.train` (see the README):
//
//   reachlab.train.start({ algo, her, preset, seed, overrides, saveEveryMs, evaluateEvery })  -> the run's spec
//   reachlab.train.pause(), resume(), stop(), download(), forget()
//   await reachlab.train.saved()  -> the summary of the run this browser keeps, or null
//   reachlab.train.status()  -> { state, progress, points, stepsPerSecond, evaluation, saved, error, message }
//   await reachlab.train.until((status) => boolean, timeoutMs)
//
// The run trains for the robot and environment shown when it starts (a robot dropped onto the
// page too: the worker rebuilds it from its URDF and reach.toml). Every few seconds the
// worker sends the current actor, which the page plans with (as the policy "trained in this
// tab"), as long as the robot and environment shown are the run's.

const CURVE_COLOURS = { run: '#2bb3c0', shipped: '#9a9a9a', threshold: '#c0a02b' };
/** The environments' success thresholds in the paper's tables (E1: 0.98; E2 and E3: 0.80). */
const THRESHOLD = { e1: 0.98 };

const el = (id) => document.getElementById(id);

/** The summary of the run the worker keeps in IndexedDB (web/train-worker.js), or null. */
function savedSummary() {
  return new Promise((resolve, reject) => {
    if (!globalThis.indexedDB) {
      resolve(null);
      return;
    }
    const request = indexedDB.open('reachlab-training', 1);
    request.onupgradeneeded = () => request.result.createObjectStore('runs');
    request.onerror = () => reject(request.error);
    request.onsuccess = () => {
      const db = request.result;
      const get = db.transaction('runs', 'readonly').objectStore('runs').get('current-summary');
      get.onsuccess = () => {
        db.close();
        resolve(get.result ?? null);
      };
      get.onerror = () => {
        db.close();
        reject(get.error);
      };
    };
  });
}

export function setupTraining(reachlab) {
  const ui = {
    panel: el('train-panel'),
    algo: el('train-algo'),
    her: el('train-her'),
    preset: el('train-preset'),
    seed: el('train-seed'),
    start: el('train-start'),
    pause: el('train-pause'),
    resume: el('train-resume'),
    stop: el('train-stop'),
    download: el('train-download'),
    canvas: el('train-curve'),
    status: el('train-status'),
    error: el('train-error'),
  };
  const status = {
    state: 'idle',
    spec: null,
    progress: null,
    points: [],
    stepsPerSecond: null,
    evaluation: null,
    evaluations: [],
    saved: null,
    error: null,
    message: null,
    policies: 0,
    startedAt: null,
    elapsedMs: 0,
  };
  let shipped = null;
  let worker = null;
  let workerReady = null;
  let downloadWaiter = null;
  const listeners = new Set();

  function ensureWorker() {
    if (worker) return workerReady;
    worker = new Worker(new URL('./train-worker.js', import.meta.url), { type: 'module' });
    workerReady = new Promise((resolve, reject) => {
      worker.addEventListener('message', function first(event) {
        if (event.data?.type === 'ready') {
          worker.removeEventListener('message', first);
          resolve();
        } else if (event.data?.type === 'error') {
          reject(new Error(event.data.message));
        }
      });
      worker.addEventListener('error', (event) => reject(new Error(event.message)));
    });
    worker.addEventListener('message', (event) => receive(event.data));
    worker.addEventListener('error', (event) => {
      showError(`The training worker failed: ${event.message}`);
    });
    return workerReady;
  }

  function showError(text) {
    status.error = text;
    ui.error.textContent = text;
    ui.error.hidden = false;
    changed();
  }

  function receive(message) {
    switch (message.type) {
      case 'progress':
        if (message.restored) status.points = [];
        status.state = message.state;
        status.progress = message.progress;
        status.points.push(...(message.points ?? []));
        if (message.stepsPerSecond != null) status.stepsPerSecond = message.stepsPerSecond;
        if (message.evaluation) status.evaluation = message.evaluation;
        if (status.startedAt != null && status.state !== 'running') {
          status.elapsedMs += performance.now() - status.startedAt;
          status.startedAt = null;
        }
        break;
      case 'policy':
        status.policies += 1;
        plan(message.json, message.weights);
        break;
      case 'evaluation':
        status.evaluation = message.evaluation;
        status.evaluations.push({ ...message.evaluation, trainingMs: message.trainingMs });
        break;
      case 'saved':
        status.saved = message.run;
        break;
      case 'download': {
        const blob = new Blob([message.bytes], { type: 'application/zip' });
        const a = document.createElement('a');
        a.href = URL.createObjectURL(blob);
        a.download = message.name;
        document.body.append(a);
        a.click();
        a.remove();
        setTimeout(() => URL.revokeObjectURL(a.href), 10000);
        downloadWaiter?.resolve({ name: message.name, bytes: message.bytes.byteLength });
        downloadWaiter = null;
        break;
      }
      case 'error':
        if (message.state) status.state = message.state;
        showError(message.message);
        downloadWaiter?.reject(new Error(message.message));
        downloadWaiter = null;
        break;
      default:
        break;
    }
    changed();
  }

  /** Plans with the run's actor while the scene is the run's (else the page's own policy stays). */
  function plan(json, weights) {
    const shown = reachlab.state();
    const spec = status.spec ?? status.saved?.spec;
    if (!spec || shown.robot !== spec.env.robot || shown.env !== spec.env.env) return;
    try {
      reachlab.loadTrainedPolicy(json, new Uint8Array(weights));
      status.message = null;
    } catch (error) {
      status.message = `The policy trained here could not be loaded: ${error?.message ?? error}`;
    }
  }

  function changed() {
    render();
    for (const f of [...listeners]) f(status);
  }

  function render() {
    const s = status.state;
    const running = s === 'running';
    ui.start.disabled = running;
    ui.pause.disabled = !running;
    ui.resume.disabled = !(s === 'paused' || s === 'stopped' || (s === 'idle' && status.saved));
    ui.stop.disabled = !(running || s === 'paused');
    ui.download.disabled = !(status.progress && status.progress.timesteps > 0);
    const p = status.progress;
    const parts = [];
    if (p) {
      parts.push(`${p.timesteps.toLocaleString('en')} / ${p.total_timesteps.toLocaleString('en')} steps`);
      parts.push(`${p.episodes.toLocaleString('en')} episodes`);
      if (p.success_rate != null) parts.push(`success (last 100) ${p.success_rate.toFixed(2)}`);
      if (p.ep_rew_mean != null) parts.push(`reward ${p.ep_rew_mean.toFixed(3)}`);
      if (p.ep_len_mean != null) parts.push(`length ${p.ep_len_mean.toFixed(1)}`);
    }
    if (status.stepsPerSecond) parts.push(`${Math.round(status.stepsPerSecond)} steps/s`);
    const e = status.evaluation;
    if (e) {
      parts.push(
        `greedy on ${e.metrics.episodes} seeded targets: ${e.metrics.success_rate.toFixed(2)}, ` +
          `${(1000 * e.metrics.mean_abs_position_error).toFixed(2)} mm`,
      );
    }
    const label = { idle: 'Ready', running: 'Training', paused: 'Paused', stopped: 'Stopped', finished: 'Finished', failed: 'Failed' }[s] ?? s;
    ui.status.textContent = `${label}${parts.length ? ': ' + parts.join(' · ') : ''}`;
    if (s === 'idle' && status.saved && !p) {
      const r = status.saved;
      ui.status.textContent = `A saved run (${r.spec.env.robot} ${r.spec.env.env} ${r.spec.algo}${r.spec.her ? '+HER' : ''}, ${r.spec.preset}, ${r.timesteps.toLocaleString('en')} steps): Resume continues it`;
    }
    ui.panel.dataset.state = s;
    drawCurve();
  }

  function drawCurve() {
    const c = ui.canvas;
    const g = c.getContext('2d');
    if (!g) return;
    const w = c.width;
    const h = c.height;
    const pad = { l: 30, r: 6, t: 8, b: 18 };
    g.clearRect(0, 0, w, h);
    g.font = '10px sans-serif';
    g.fillStyle = '#888';
    g.strokeStyle = '#555';
    g.lineWidth = 1;
    g.strokeRect(pad.l, pad.t, w - pad.l - pad.r, h - pad.t - pad.b);
    const total = status.progress?.total_timesteps ?? 1;
    const x = (t) => pad.l + ((w - pad.l - pad.r) * Math.min(t, total)) / total;
    const y = (v) => pad.t + (h - pad.t - pad.b) * (1 - v);
    for (const v of [0, 0.5, 1]) g.fillText(v.toFixed(1), 4, y(v) + 3);
    g.fillText('0', pad.l, h - 5);
    const end = `${(total / 1000).toLocaleString('en')}k steps`;
    g.fillText(end, w - pad.r - g.measureText(end).width, h - 5);
    const env = status.spec?.env?.env ?? status.saved?.spec?.env?.env;
    const threshold = THRESHOLD[env] ?? 0.8;
    g.strokeStyle = CURVE_COLOURS.threshold;
    g.setLineDash([3, 3]);
    g.beginPath();
    g.moveTo(x(0), y(threshold));
    g.lineTo(x(total), y(threshold));
    g.stroke();
    g.setLineDash([]);
    const line = (points, colour) => {
      if (!points?.length) return;
      g.strokeStyle = colour;
      g.lineWidth = 1.5;
      g.beginPath();
      points.forEach(([t, v], i) => (i ? g.lineTo(x(t), y(v)) : g.moveTo(x(t), y(v))));
      g.stroke();
    };
    if (shipped) line(shipped.points.filter(([t]) => t <= total), CURVE_COLOURS.shipped);
    line(status.points.map((p) => [p.timesteps, p.success_rate]), CURVE_COLOURS.run);
  }

  /** The shipped policy's curve of the same robot, environment and algorithm, if any. */
  async function fetchShipped(spec) {
    shipped = null;
    const algo = spec.her ? `${spec.algo}_her` : spec.algo;
    try {
      const response = await fetch(`policies/${spec.env.robot}/${spec.env.env}/${algo}/curve.json`);
      if (response.ok) shipped = await response.json();
    } catch {
      shipped = null;
    }
    render();
  }

  function specFromForm(options = {}) {
    const shown = reachlab.state();
    const seed = Number(options.seed ?? ui.seed.value ?? 0);
    if (!Number.isInteger(seed) || seed < 0) throw new Error(`the seed must be a whole number ≥ 0, not ${options.seed ?? ui.seed.value}`);
    return {
      env: { robot: shown.robot, env: shown.env },
      algo: options.algo ?? ui.algo.value,
      her: options.her ?? ui.her.checked,
      preset: options.preset ?? ui.preset.value,
      overrides: options.overrides ?? {},
      seed,
    };
  }

  async function start(options) {
    ui.error.hidden = true;
    status.error = null;
    const spec = specFromForm(options);
    if (options) {
      ui.algo.value = spec.algo;
      ui.her.checked = spec.her;
      ui.preset.value = spec.preset;
      ui.seed.value = String(spec.seed);
    }
    // A robot dropped onto the page trains from its URDF and reach.toml (the worker rebuilds it).
    const robot = reachlab.droppedRobotTexts();
    await ensureWorker();
    Object.assign(status, {
      state: 'running',
      spec,
      progress: null,
      points: [],
      stepsPerSecond: null,
      evaluation: null,
      evaluations: [],
      policies: 0,
      startedAt: performance.now(),
      elapsedMs: 0,
    });
    worker.postMessage({
      type: 'start',
      spec,
      robot: robot ? { urdf: robot.urdf, toml: robot.toml } : null,
      saveEveryMs: options?.saveEveryMs,
      evaluateEvery: options?.evaluateEvery,
    });
    if (!robot) fetchShipped(spec);
    else shipped = null;
    changed();
    return spec;
  }

  const send = async (type) => {
    await ensureWorker();
    worker.postMessage({ type });
  };

  async function resume() {
    ui.error.hidden = true;
    status.error = null;
    if (!status.spec && status.saved) {
      status.spec = status.saved.spec;
      status.points = [];
      fetchShipped(status.spec);
    }
    status.startedAt = performance.now();
    await send('resume');
  }

  async function download() {
    await ensureWorker();
    const done = new Promise((resolve, reject) => {
      downloadWaiter = { resolve, reject };
    });
    worker.postMessage({ type: 'download' });
    return done;
  }

  function until(predicate, timeoutMs = 120000) {
    return new Promise((resolve, reject) => {
      const check = (s) => {
        if (predicate(s)) {
          listeners.delete(check);
          clearTimeout(timer);
          resolve(snapshot());
        }
      };
      const timer = setTimeout(() => {
        listeners.delete(check);
        reject(new Error(`reachlab.train.until: not within ${timeoutMs} ms (${JSON.stringify(snapshot().progress)})`));
      }, timeoutMs);
      listeners.add(check);
      check(status);
    });
  }

  function snapshot() {
    const elapsed = status.elapsedMs + (status.startedAt != null ? performance.now() - status.startedAt : 0);
    return JSON.parse(JSON.stringify({ ...status, elapsedMs: elapsed }));
  }

  const guarded = (f) => (...args) =>
    f(...args).catch((error) => {
      showError(error?.message ?? String(error));
      throw error;
    });

  ui.start.addEventListener('click', () => guarded(start)().catch(() => {}));
  ui.pause.addEventListener('click', () => guarded(send)('pause').catch(() => {}));
  ui.resume.addEventListener('click', () => guarded(resume)().catch(() => {}));
  ui.stop.addEventListener('click', () => guarded(send)('stop').catch(() => {}));
  ui.download.addEventListener('click', () => guarded(download)().catch(() => {}));

  // What this browser keeps from an earlier visit (Resume continues it), read without starting
  // the worker: the training module is fetched only when a run starts or resumes.
  savedSummary()
    .then((run) => {
      if (run && !status.saved && status.state === 'idle') {
        status.saved = run;
        changed();
      }
    })
    .catch((error) => console.warn('No saved run could be read:', error?.message ?? error));
  render();

  return {
    start: guarded(start),
    pause: guarded(() => send('pause')),
    resume: guarded(resume),
    stop: guarded(() => send('stop')),
    forget: guarded(() => send('forget')),
    download: guarded(download),
    status: snapshot,
    until,
    saved: savedSummary,
  };
}
