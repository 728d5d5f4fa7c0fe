// Bootstrap of the reachlab playground: loads the wasm module, starts the app, and publishes
// its API as `window.reachlab` (documented in the README; `playground.d.ts` has the types).
//
//   reachlab.state()               -> { robot, backend, frames, joints, ee, target, ik, ... }
//   reachlab.setRobot('ur3')       -> state    (throws for an unknown id)
//   reachlab.setTarget([x, y, z])  -> state    (metres; clamped into the search box)
//   reachlab.setJoints([...])      -> state    (radians / metres, clamped to the limits)
//   reachlab.robots(), reset(), showColliders(bool), showRobot(bool),
//   setContinuous(bool), frameStats(), simulateGpuLoss(), testPanic()
//   await reachlab.setEnv('e2'), setPolicy('ddpg'), setMode('policy' | 'ik')
//   reachlab.setObstacle([x, y, z]), plan(), play(), pause(), stepOnce(), setSpeed(x)
//   await reachlab.runEpisodes(n, seed) -> the paper's metrics, as `train eval` computes them
//   reachlab.startDemo(), stopDemo(), randomTarget(), showSuccessMap(bool, z), link()
import init, { start } from './playground.js';

const message = document.getElementById('message');

/** Shows an error over the canvas unless one is already shown (the first error explains). */
function showError(text) {
  console.error(text);
  if (!message || (!message.hidden && message.classList.contains('error'))) return;
  message.textContent = text;
  message.className = 'message error';
  message.hidden = false;
}

// A panic aborts the module; the calls after it fail with a RuntimeError. The panic hook has
// already put its message on the page; anything else that escapes lands here.
window.addEventListener('error', (event) => showError(`Unexpected error: ${event.message}`));
window.addEventListener('unhandledrejection', (event) =>
  showError(`Unexpected error: ${event.reason?.message ?? event.reason}`));

try {
  await init(); // fetches playground_bg.wasm beside playground.js
  window.reachlab = await start();
  document.documentElement.dataset.ready = 'true';
} catch (error) {
  showError(`The playground could not start: ${error?.message ?? error}`);
  document.getElementById('status').textContent = 'Not running.';
}
