//! The page's JavaScript API: [`WebHandle`], published as `window.reachlab`, and the state
//! snapshot it returns.

use std::rc::Rc;

use glam::DVec3;
use js_sys::{Array, Object, Promise, Reflect};
use wasm_bindgen::JsCast as _;
use wasm_bindgen::prelude::{JsError, JsValue, wasm_bindgen};
use wasm_bindgen_futures::future_to_promise;
use web_sys::HtmlOptionElement;

use super::frame::Shared;
use super::messages::stopped;
use super::policies;
use super::state::{comparison_info, map_info, metrics, object, plan_info, policy_info};
use super::{WebApp, js_error};
use crate::{Mode, PlaygroundError, Side, ViewOptions};

/// The policy id of a run training in the tab.
pub(super) const TRAINED_IN_TAB: &str = "trained in this tab";

/// The speeds the page offers (`setSpeed` accepts any in between).
pub(super) const SPEEDS: (f64, f64) = (0.25, 8.0);

/// A JS `Error` with `message` (what promises reject with).
fn error(message: &str) -> JsValue {
    JsError::new(message).into()
}

/// `[x, y, z]` from a script: an array of three finite numbers, else an error naming `call`.
fn xyz(call: &str, value: &JsValue) -> Result<DVec3, JsError> {
    let bad = || {
        JsError::new(&format!(
            "{call} takes [x, y, z] (three finite numbers, metres), got {}",
            js_sys::JSON::stringify(value)
                .ok()
                .and_then(|s| s.as_string())
                .unwrap_or_else(|| format!("{value:?}"))
        ))
    };
    let array = value.dyn_ref::<Array>().ok_or_else(bad)?;
    if array.length() != 3 {
        return Err(bad());
    }
    let v: Vec<f64> = array.iter().filter_map(|x| x.as_f64()).collect();
    match v[..] {
        [x, y, z] if v.iter().all(|c| c.is_finite()) => Ok(DVec3::new(x, y, z)),
        _ => Err(bad()),
    }
}

/// The playground's JavaScript API, published as `window.reachlab` by `web/main.js`: for
/// tests, and for teaching labs that script the page from the console.
///
/// Positions are `[x, y, z]` arrays in metres (world frame, z up), joints are radians (metres
/// for prismatic joints), in the robot's joint order. Every setter redraws, keeps the page's
/// controls in step, and throws an `Error` for bad input (the page also shows it).
#[wasm_bindgen]
pub struct WebHandle {
    shared: Rc<Shared>,
}

impl WebHandle {
    /// The API of the page that `shared` runs.
    pub(super) fn new(shared: Rc<Shared>) -> Self {
        Self { shared }
    }
}

#[wasm_bindgen]
impl WebHandle {
    /// A snapshot of the page: `{ robot, robotName, droppedRobot (a robot dropped onto the
    /// page, or given to `loadRobotFiles`), backend ("webgpu" | "webgl2"), frames
    /// (frames drawn so far), firstFrameMs (performance.now() when the first frame was
    /// presented), joints, jointNames, ee (tool position), target (the clamped target IK aims
    /// at), requestedTarget, distance (tool to target, m), ik ("reached" | "unreachable" |
    /// "manual"), converged, clamped, showColliders, showRobot, targetScreen and eeScreen (CSS
    /// pixels in the canvas, or null), canvasSize, status (the status line), stopped (after a
    /// panic or a lost GPU) }`.
    #[wasm_bindgen(unchecked_return_type = "State")]
    pub fn state(&self) -> Result<JsValue, JsError> {
        self.shared
            .app
            .borrow()
            .state()
            .map_err(|e| JsError::new(&js_error(e)))
    }

    /// Ids and display names of the robots: `[{ id, name }, …]`.
    #[wasm_bindgen(unchecked_return_type = "{ id: string; name: string }[]")]
    pub fn robots(&self) -> Result<JsValue, JsError> {
        let app = self.shared.app.borrow();
        let list = Array::new();
        for option in (0..app.dom.robot.length()).filter_map(|i| app.dom.robot.item(i)) {
            let Ok(option) = option.dyn_into::<HtmlOptionElement>() else {
                continue;
            };
            let entry = Object::new();
            Reflect::set(&entry, &"id".into(), &option.value().into())
                .and_then(|_| Reflect::set(&entry, &"name".into(), &option.text().into()))
                .map_err(|e| JsError::new(&js_error(e)))?;
            list.push(&entry);
        }
        Ok(list.into())
    }

    /// Switches to robot `id` (see `robots()`), at its home with the target at the centre of
    /// its target box; returns the new state. Throws for an unknown id (the robot stays).
    #[wasm_bindgen(js_name = setRobot, unchecked_return_type = "State")]
    pub fn set_robot(&self, id: &str) -> Result<JsValue, JsError> {
        let state = self.apply(|app| app.set_robot(id))?;
        policies::ensure_in_background(&self.shared);
        Ok(state)
    }

    /// Moves the target to `[x, y, z]` (clamped into the search box) and lets the robot follow
    /// by IK; returns the new state (see `ik`, `clamped`, `converged`).
    #[wasm_bindgen(js_name = setTarget, unchecked_return_type = "State")]
    pub fn set_target(&self, xyz: Vec<f64>) -> Result<JsValue, JsError> {
        let [x, y, z] = xyz[..] else {
            return Err(JsError::new(&format!(
                "setTarget takes [x, y, z], got {} numbers",
                xyz.len()
            )));
        };
        self.apply(|app| app.playground.set_target(DVec3::new(x, y, z)).map(drop))
    }

    /// Sets every joint (clamped to its limits), as the sliders do; returns the new state.
    #[wasm_bindgen(js_name = setJoints, unchecked_return_type = "State")]
    pub fn set_joints(&self, joints: Vec<f64>) -> Result<JsValue, JsError> {
        self.apply(|app| app.playground.set_joints(&joints))
    }

    /// Shows or hides the colliders' oriented boxes; returns the new state.
    #[wasm_bindgen(js_name = showColliders, unchecked_return_type = "State")]
    pub fn show_colliders(&self, show: bool) -> Result<JsValue, JsError> {
        self.apply(|app| {
            app.playground.set_options(ViewOptions {
                colliders: show,
                ..app.playground.options()
            });
            Ok(())
        })
    }

    /// Shows or hides the robot's visual geometry; returns the new state.
    #[wasm_bindgen(js_name = showRobot, unchecked_return_type = "State")]
    pub fn show_robot(&self, show: bool) -> Result<JsValue, JsError> {
        self.apply(|app| {
            app.playground.set_options(ViewOptions {
                robot: show,
                ..app.playground.options()
            });
            Ok(())
        })
    }

    /// Home joints, target at the centre of the target box; returns the new state.
    #[wasm_bindgen(unchecked_return_type = "State")]
    pub fn reset(&self) -> Result<JsValue, JsError> {
        self.apply(|app| app.playground.reset().map(drop))
    }

    /// Redraw every animation frame (`true`, for benchmarks) or only after changes (`false`,
    /// the default). Clears the frame statistics.
    #[wasm_bindgen(js_name = setContinuous)]
    pub fn set_continuous(&self, continuous: bool) {
        self.shared.set_continuous(continuous);
    }

    /// Timing of the last (up to) 120 frames drawn: `{ frames, cpuMeanMs, cpuMedianMs,
    /// cpuP95Ms, cpuMaxMs, intervalMeanMs, fps }` (CPU time: the whole animation-frame
    /// callback — playback, planning, success map, readouts, scene, upload, encoding, submit,
    /// present; interval: between frame starts), or `null` before the first frame.
    #[wasm_bindgen(js_name = frameStats, unchecked_return_type = "{ frames: number; cpuMeanMs: number; cpuMedianMs: number; cpuP95Ms: number; cpuMaxMs: number; intervalMeanMs: number; fps: number } | null")]
    pub fn frame_stats(&self) -> Result<JsValue, JsError> {
        let Some(s) = self.shared.app.borrow().stats.summary() else {
            return Ok(JsValue::NULL);
        };
        let out = Object::new();
        for (key, value) in [
            ("frames", s.frames as f64),
            ("cpuMeanMs", s.cpu_mean_ms),
            ("cpuMedianMs", s.cpu_median_ms),
            ("cpuP95Ms", s.cpu_p95_ms),
            ("cpuMaxMs", s.cpu_max_ms),
            ("intervalMeanMs", s.interval_mean_ms),
            ("fps", s.fps),
        ] {
            Reflect::set(&out, &key.into(), &value.into())
                .map_err(|e| JsError::new(&js_error(e)))?;
        }
        Ok(out.into())
    }

    /// Test hook: loses the GPU on purpose (WebGL: `WEBGL_lose_context`; WebGPU: destroys the
    /// device), to check that the page recovers and says so. `fallBack`: the recovery skips the
    /// backends the page started with and goes straight to WebGL2, as when they fail.
    #[wasm_bindgen(js_name = simulateGpuLoss)]
    pub fn simulate_gpu_loss(&self, fall_back: Option<bool>) -> Result<(), JsError> {
        if stopped() {
            return Err(JsError::new("the playground has stopped; reload the page"));
        }
        if super::recover::suspended() {
            return Err(JsError::new(
                "the page is still recovering from a GPU loss; try again once it draws",
            ));
        }
        if fall_back == Some(true) {
            super::recover::fall_back_next_time();
        }
        let app = self.shared.app.borrow();
        app.gpu
            .lose(&app.dom.canvas)
            .map_err(|e| JsError::new(&js_error(e)))
    }

    /// Test hook: panics inside the module, to check that the page shows the panic. The
    /// module is unusable afterwards (reload the page).
    #[wasm_bindgen(js_name = testPanic)]
    pub fn test_panic(&self) {
        panic!("testPanic() was called");
    }

    fn apply(
        &self,
        change: impl FnOnce(&mut WebApp) -> Result<(), PlaygroundError>,
    ) -> Result<JsValue, JsError> {
        if stopped() {
            return Err(JsError::new("the playground has stopped; reload the page"));
        }
        self.shared
            .change(change)
            .map_err(|e| JsError::new(&e.to_string()))?;
        self.state()
    }

    /// A promise of `work` on the page, resolving to the state after it (rejecting with an
    /// `Error` on failure).
    fn promise<F>(&self, work: impl FnOnce(Rc<Shared>) -> F + 'static) -> Promise
    where
        F: Future<Output = Result<(), String>> + 'static,
    {
        let shared = Rc::clone(&self.shared);
        future_to_promise(async move {
            if stopped() {
                return Err(error("the playground has stopped; reload the page"));
            }
            work(Rc::clone(&shared)).await.map_err(|e| error(&e))?;
            shared.app.borrow().state()
        })
    }
}

/// `[{ name, bytes }]` from a script: names (paths) and bytes (`Uint8Array`, `ArrayBuffer` or
/// a string, as UTF-8), checked against the caps of a dropped robot before any is copied.
fn robot_files(value: &JsValue) -> Result<Vec<(String, Vec<u8>)>, String> {
    use crate::dropped::robot::RobotFiles;
    let usage =
        "loadRobotFiles takes [{ name, bytes }] (bytes: a Uint8Array, an ArrayBuffer or a string)";
    let array = value.dyn_ref::<Array>().ok_or(usage)?;
    let mut described = Vec::new();
    let mut raw = Vec::new();
    for item in array.iter() {
        let name = Reflect::get(&item, &"name".into())
            .ok()
            .and_then(|n| n.as_string())
            .ok_or(usage)?;
        let bytes = Reflect::get(&item, &"bytes".into()).map_err(|_| usage)?;
        let bytes = if let Some(text) = bytes.as_string() {
            js_sys::Uint8Array::from(text.as_bytes())
        } else if bytes.is_instance_of::<js_sys::ArrayBuffer>() {
            js_sys::Uint8Array::new(&bytes)
        } else {
            bytes.dyn_into::<js_sys::Uint8Array>().map_err(|_| usage)?
        };
        described.push(crate::dropped::DroppedFile {
            name: name.clone(),
            bytes: u64::from(bytes.length()),
        });
        raw.push((name, bytes));
    }
    // The caps of one drop (the files gathered before are counted as they are added).
    RobotFiles::new()
        .check(&described)
        .map_err(|e| e.to_string())?;
    Ok(raw.into_iter().map(|(n, b)| (n, b.to_vec())).collect())
}

#[wasm_bindgen]
impl WebHandle {
    /// Loads a robot of one's own from its files, as a drop of them onto the page does: `files`
    /// is `[{ name, bytes }]` (paths such as `arm/meshes/a.stl`; a `.zip` is unpacked; files
    /// without a URDF complete the robot given before). `options.tip`: the tip link (default:
    /// the deepest). Resolves to `{ status: "loaded" | "missing", robot, robotName, urdf,
    /// missing (the files the URDF names that are still needed), files, bytes, deriveMs,
    /// derived, report, toml, policy, policyError }`; rejects (the page says why, the robot
    /// shown stays) for a bad URDF, mesh or spec and for files over the caps.
    #[wasm_bindgen(js_name = loadRobotFiles, unchecked_return_type = "Promise<RobotLoad>")]
    pub fn load_robot_files(
        &self,
        #[wasm_bindgen(
            unchecked_param_type = "{ name: string; bytes: Uint8Array | ArrayBuffer | string }[]"
        )]
        files: JsValue,
        #[wasm_bindgen(unchecked_param_type = "{ tip?: string } | undefined")] options: JsValue,
    ) -> Promise {
        let shared = Rc::clone(&self.shared);
        future_to_promise(async move {
            if stopped() {
                return Err(error("the playground has stopped; reload the page"));
            }
            let tip = match options.is_undefined() || options.is_null() {
                true => None,
                false => Reflect::get(&options, &"tip".into())
                    .ok()
                    .and_then(|t| t.as_string()),
            };
            let files = robot_files(&files).map_err(|e| {
                super::messages::show_message(
                    super::messages::Level::Warning,
                    &format!("The dropped robot was refused: {e}. The robot shown stays."),
                );
                error(&e)
            })?;
            let outcome = super::robot_drop::load(&shared, files, tip)
                .await
                .map_err(|e| error(&e))?;
            outcome.to_js()
        })
    }

    /// What a drop onto the page does, for `web/main.js`: `entries` is `[{ path, file }]`
    /// (`File`s with their paths in a dropped folder). A robot's files go to
    /// `loadRobotFiles`' logic (resolving to its outcome), a policy's two files to the robot
    /// shown (resolving to `null`); rejects with the message shown.
    #[wasm_bindgen(js_name = dropFiles, unchecked_return_type = "Promise<RobotLoad | null>")]
    pub fn drop_files(
        &self,
        #[wasm_bindgen(unchecked_param_type = "{ path: string; file: File }[]")] entries: JsValue,
    ) -> Promise {
        let shared = Rc::clone(&self.shared);
        future_to_promise(async move {
            if stopped() {
                return Err(error("the playground has stopped; reload the page"));
            }
            let mut list = Vec::new();
            for entry in Array::from(&entries).iter() {
                let path = Reflect::get(&entry, &"path".into())
                    .ok()
                    .and_then(|p| p.as_string());
                let file = Reflect::get(&entry, &"file".into())
                    .ok()
                    .and_then(|f| f.dyn_into::<web_sys::File>().ok());
                match (path, file) {
                    (Some(path), Some(file)) => list.push((path, file)),
                    _ => return Err(error("dropFiles takes [{ path, file }]")),
                }
            }
            super::dropped::drop_files(&shared, list)
                .await
                .map_err(|e| error(&e))
        })
    }

    /// The URDF and reach-spec texts of the dropped robot shown (`{ robot, urdf, toml }`), what
    /// the training worker rebuilds it from; `null` when the robot shown is built in.
    #[wasm_bindgen(js_name = droppedRobotTexts, unchecked_return_type = "{ robot: string; urdf: string; toml: string } | null")]
    pub fn dropped_robot_texts(&self) -> Result<JsValue, JsError> {
        let app = self.shared.app.borrow();
        if !app.playground.is_dropped_robot() {
            return Ok(JsValue::NULL);
        }
        match &app.robots.texts {
            Some((urdf, toml)) => super::state::object(&[
                ("robot", app.playground.robot_id().into()),
                ("urdf", urdf.as_str().into()),
                ("toml", toml.as_str().into()),
            ])
            .map_err(|e| JsError::new(&js_error(e))),
            None => Ok(JsValue::NULL),
        }
    }

    /// Plays the actor of a run training in this tab (what `web/train.js` receives from its
    /// worker: `policy.json`'s text and the weights' bytes) for the scene shown, as the policy
    /// "trained in this tab"; returns the state. Throws for files that do not load or a policy
    /// for another robot or environment than the one shown (the page goes on as it was).
    #[wasm_bindgen(js_name = loadTrainedPolicy, unchecked_return_type = "State")]
    pub fn load_trained_policy(&self, json: &str, weights: &[u8]) -> Result<JsValue, JsError> {
        if stopped() {
            return Err(JsError::new("the playground has stopped; reload the page"));
        }
        super::dropped::install(
            &self.shared,
            TRAINED_IN_TAB,
            json,
            weights,
            "policy.json",
            "actor.bpk",
        )
        .map_err(|e| JsError::new(&e))?;
        self.state()
    }

    /// Switches environment (`"e1"` or `"e2"`) and loads its default policy; resolves to the
    /// state once the policy is loaded (or known to be missing). Rejects for an unknown id.
    #[wasm_bindgen(js_name = setEnv, unchecked_return_type = "Promise<State>")]
    pub fn set_env(&self, env: String) -> Promise {
        self.promise(move |shared| async move {
            let id = crate::share::parse_env(&env)
                .ok_or_else(|| PlaygroundError::UnknownEnv { id: env.clone() }.to_string())?;
            shared
                .change(|app| app.set_env(id))
                .map_err(|e| e.to_string())?;
            policies::ensure(&shared).await.map(drop).or(Ok(()))
        })
    }

    /// Chooses the policy `algo` (a folder name of the manifest's entries for the robot and
    /// environment: `td3`, `ddpg`, `td3_her`, …), fetching it if needed; resolves to the state
    /// once it plans. Rejects when there is no such policy or it fails to load (the page then
    /// stays in IK mode and says why).
    #[wasm_bindgen(js_name = setPolicy, unchecked_return_type = "Promise<State>")]
    pub fn set_policy(&self, algo: String) -> Promise {
        self.promise(move |shared| async move {
            {
                let mut app = shared.app.borrow_mut();
                let (robot, env) = (
                    app.playground.robot_id().to_owned(),
                    app.playground.env_id(),
                );
                if let Some(manifest) = &app.policies.manifest {
                    manifest
                        .choose(&robot, env, Some(&algo))
                        .map_err(|e| e.to_string())?;
                }
                app.policies.wanted = Some(algo);
            }
            match policies::ensure(&shared).await? {
                Some(_) => Ok(()),
                None => Err("no policy was loaded".to_owned()),
            }
        })
    }

    /// Switches mode: `"policy"` (the trained policy plans and the robot plays the plan;
    /// fetches the policy if needed) or `"ik"` (IK follows the target at once). Rejects for an
    /// unknown mode, and for `"policy"` where no policy exists for the robot and environment.
    #[wasm_bindgen(js_name = setMode, unchecked_return_type = "Promise<State>")]
    pub fn set_mode(&self, mode: String) -> Promise {
        self.promise(move |shared| async move {
            let mode = Mode::parse(&mode).map_err(|e| e.to_string())?;
            shared
                .change(|app| app.playground.set_mode(mode))
                .map_err(|e| e.to_string())?;
            if mode == Mode::Policy {
                let loaded = policies::ensure(&shared).await?;
                if loaded.is_none() {
                    let app = shared.app.borrow();
                    return Err(app.playground.no_policy().to_string());
                }
            }
            Ok(())
        })
    }

    /// Moves the obstacle (E2, E3) to `[x, y, z]` (clamped into the search box) and, in E3,
    /// gives it `radius` (metres; left out: the radius stays); in Policy mode the policy
    /// replans. Returns the state; throws for anything but three finite numbers, a radius that
    /// is not a number in `(0, 0.5]`, a radius in E2 (the paper's obstacle has one size), and
    /// in E1. Nothing changes when it throws.
    #[wasm_bindgen(js_name = setObstacle, unchecked_return_type = "State")]
    pub fn set_obstacle(
        &self,
        xyz_value: JsValue,
        #[wasm_bindgen(unchecked_param_type = "number | undefined")] radius: JsValue,
    ) -> Result<JsValue, JsError> {
        let centre = xyz("setObstacle", &xyz_value)?;
        let radius = match radius.is_undefined() || radius.is_null() {
            true => None,
            false => Some(radius.as_f64().ok_or_else(|| {
                JsError::new(&format!(
                    "setObstacle's radius is a number of metres, got {}",
                    js_sys::JSON::stringify(&radius)
                        .ok()
                        .and_then(|s| s.as_string())
                        .unwrap_or_else(|| format!("{radius:?}"))
                ))
            })?),
        };
        self.apply(|app| app.playground.place_obstacle(centre, radius).map(drop))
    }

    /// The plan the robot plays: `{ path, steps, outcome, reward, summary, positionError,
    /// target, obstacle, distances, rewards, observations, actions }`. Throws outside Policy
    /// mode or before a policy is loaded.
    #[wasm_bindgen(unchecked_return_type = "PlanInfo")]
    pub fn plan(&self) -> Result<JsValue, JsError> {
        let app = self.shared.app.borrow();
        let plan = app
            .playground
            .plan()
            .ok_or_else(|| JsError::new(&app.playground.no_policy().to_string()))?;
        plan_info(plan).map_err(|e| JsError::new(&js_error(e)))
    }

    /// Compare: plans the scene shown with RRT-Connect too (from the plan's start joints to its
    /// target, around the obstacle shown, seeded with the page's seed), measures both alike and
    /// draws the planner's tool path in violet beside the policy's; returns the comparison.
    /// Throws outside Policy mode or without a plan. A planner that finds no path is not an
    /// error: `planner.found` is false and `planner.error` says why.
    #[wasm_bindgen(unchecked_return_type = "ComparisonInfo")]
    pub fn compare(&self) -> Result<JsValue, JsError> {
        if stopped() {
            return Err(JsError::new("the playground has stopped; reload the page"));
        }
        self.shared
            .change(WebApp::compare)
            .map_err(|e| JsError::new(&e.to_string()))?;
        self.comparison()
    }

    /// The comparison of the scene shown, or `null` (none made, or the target, the obstacle or
    /// the plan changed since).
    #[wasm_bindgen(unchecked_return_type = "ComparisonInfo | null")]
    pub fn comparison(&self) -> Result<JsValue, JsError> {
        let app = self.shared.app.borrow();
        let p = &app.playground;
        match p.comparison() {
            None => Ok(JsValue::NULL),
            Some(c) => {
                comparison_info(c, p.compared_playing()).map_err(|e| JsError::new(&js_error(e)))
            }
        }
    }

    /// Plays one side of the comparison from the plan's start: `"policy"` (its plan again) or
    /// `"planner"` (RRT-Connect's path, at the page's speed); returns the state. Throws without
    /// a comparison of the scene shown, or for the planner when it found no path.
    #[wasm_bindgen(js_name = playCompared, unchecked_return_type = "State")]
    pub fn play_compared(&self, side: &str) -> Result<JsValue, JsError> {
        let side = Side::parse(side).map_err(|e| JsError::new(&e.to_string()))?;
        self.apply(|app| app.playground.play_compared(side))
    }

    /// The IK follow's orientation slerp: `"shortest"` (the default, the short way round) or
    /// `"paper"` (the paper's code: no hemisphere check, so from a tool orientation whose
    /// quaternion has the opposite sign the waypoints go the long way round and IK usually
    /// fails); returns the state.
    #[wasm_bindgen(js_name = setIkSlerp, unchecked_return_type = "State")]
    pub fn set_ik_slerp(&self, slerp: &str) -> Result<JsValue, JsError> {
        let mode = match slerp {
            "paper" => kinematics::SlerpMode::Paper,
            "shortest" => kinematics::SlerpMode::ShortestPath,
            other => {
                return Err(JsError::new(&format!(
                    "setIkSlerp takes \"shortest\" or \"paper\", got {other:?}"
                )));
            }
        };
        self.apply(|app| app.playground.set_ik_slerp(mode))
    }

    /// Plays (the clock runs); returns the state.
    #[wasm_bindgen(unchecked_return_type = "State")]
    pub fn play(&self) -> Result<JsValue, JsError> {
        self.apply(|app| {
            app.playground.clock_mut().set_paused(false);
            Ok(())
        })
    }

    /// Pauses (the robot stands where it is in the plan); returns the state.
    #[wasm_bindgen(unchecked_return_type = "State")]
    pub fn pause(&self) -> Result<JsValue, JsError> {
        self.apply(|app| {
            app.playground.clock_mut().set_paused(true);
            Ok(())
        })
    }

    /// Plays one step of the plan at once (meant for a paused clock); returns the state.
    /// Throws outside Policy mode.
    #[wasm_bindgen(js_name = stepOnce, unchecked_return_type = "State")]
    pub fn step_once(&self) -> Result<JsValue, JsError> {
        self.apply(|app| app.playground.step_once().map(drop))
    }

    /// Sets the playback speed (0.25 to 8; 1 = a step per 0.1 s); returns the state.
    #[wasm_bindgen(js_name = setSpeed, unchecked_return_type = "State")]
    pub fn set_speed(&self, speed: f64) -> Result<JsValue, JsError> {
        if !(SPEEDS.0..=SPEEDS.1).contains(&speed) {
            return Err(JsError::new(&format!(
                "the speed must be {} to {}, got {speed}",
                SPEEDS.0, SPEEDS.1
            )));
        }
        self.apply(|app| app.playground.clock_mut().set_speed(speed))
    }

    /// The paper's Tables 5–6 test in the page: `n` episodes with targets from seeds `seed,
    /// seed + 1, …` from the home joints, with the obstacle where it was trained, computed by
    /// `eval::evaluate` exactly as `train eval --episodes n --seed seed` does. Fetches the
    /// scene's policy if needed. Resolves to `{ episodes, successRate, meanReward,
    /// meanEpisodeLength, meanAbsPositionError, policy, seed }`.
    #[wasm_bindgen(js_name = runEpisodes, unchecked_return_type = "Promise<Metrics>")]
    pub fn run_episodes(&self, n: f64, seed: f64) -> Promise {
        let shared = Rc::clone(&self.shared);
        future_to_promise(async move {
            let valid = |x: f64| x.is_finite() && x >= 0.0 && x.fract() == 0.0 && x < 2f64.powi(53);
            if !valid(n) || !valid(seed) {
                return Err(error(&format!(
                    "runEpisodes takes an episode count and a seed (whole numbers), got {n}, {seed}"
                )));
            }
            if policies::ensure(&shared)
                .await
                .map_err(|e| error(&e))?
                .is_none()
            {
                let app = shared.app.borrow();
                return Err(error(&app.playground.no_policy().to_string()));
            }
            let app = shared.app.borrow();
            let policy = app
                .playground
                .policy()
                .ok_or_else(|| error(&app.playground.no_policy().to_string()))?;
            let (m, _) = policy
                .planner()
                .evaluate(n as usize, seed as u64)
                .map_err(|e| error(&e.to_string()))?;
            metrics(
                &m,
                &[
                    ("policy", policy.planner().id().into()),
                    ("seed", seed.into()),
                ],
            )
        })
    }

    /// Starts the demo loop (random targets from the target box, seeds from `state().seed`,
    /// each episode from the home joints: the paper's test, live); returns the state.
    #[wasm_bindgen(js_name = startDemo, unchecked_return_type = "State")]
    pub fn start_demo(&self) -> Result<JsValue, JsError> {
        self.apply(|app| app.playground.start_demo())
    }

    /// Stops the demo loop after the episode in flight; returns the state.
    #[wasm_bindgen(js_name = stopDemo, unchecked_return_type = "State")]
    pub fn stop_demo(&self) -> Result<JsValue, JsError> {
        self.apply(|app| {
            app.playground.stop_demo();
            Ok(())
        })
    }

    /// Moves the target to a random point of the target box (the target the environment
    /// draws for the next seed); returns the state.
    #[wasm_bindgen(js_name = randomTarget, unchecked_return_type = "State")]
    pub fn random_target(&self) -> Result<JsValue, JsError> {
        self.apply(|app| app.playground.random_target().map(drop))
    }

    /// Sets the first seed of the demo loop and of random targets; returns the state.
    #[wasm_bindgen(js_name = setSeed, unchecked_return_type = "State")]
    pub fn set_seed(&self, seed: f64) -> Result<JsValue, JsError> {
        if !(seed.is_finite() && seed >= 0.0 && seed.fract() == 0.0 && seed < 2f64.powi(53)) {
            return Err(JsError::new(&format!(
                "the seed must be a whole number from 0, got {seed}"
            )));
        }
        self.apply(|app| {
            app.playground.set_seed(seed as u64);
            Ok(())
        })
    }

    /// Shows or hides the success map (`z`: the slice's height, inside the target box; left
    /// out: where it is); returns the state. It fills in over the next frames.
    #[wasm_bindgen(js_name = showSuccessMap, unchecked_return_type = "State")]
    pub fn show_success_map(&self, show: bool, z: Option<f64>) -> Result<JsValue, JsError> {
        self.apply(|app| {
            if let Some(z) = z {
                app.playground.set_success_map_z(z)?;
            }
            app.playground.show_success_map(show);
            Ok(())
        })
    }

    /// The success map as far as it is computed: `{ shown, z, total, done, reached, points:
    /// [{ target, outcome, steps }] }`.
    #[wasm_bindgen(js_name = successMap, unchecked_return_type = "SuccessMapInfo")]
    pub fn success_map(&self) -> Result<JsValue, JsError> {
        let app = self.shared.app.borrow();
        let p = &app.playground;
        map_info(p.success_map_shown(), p.success_map_z(), p.success_map())
            .map_err(|e| JsError::new(&js_error(e)))
    }

    /// The policies shipped with the site (`policies/manifest.json`), all robots.
    #[wasm_bindgen(unchecked_return_type = "PolicyInfo[]")]
    pub fn policies(&self) -> Result<JsValue, JsError> {
        let app = self.shared.app.borrow();
        let list = Array::new();
        for entry in app.policies.manifest.iter().flat_map(|m| &m.policies) {
            list.push(&policy_info(entry).map_err(|e| JsError::new(&js_error(e)))?);
        }
        Ok(list.into())
    }

    /// Where world point `[x, y, z]` appears in the canvas (CSS pixels), `null` behind the
    /// camera: for scripts that point the mouse at a path.
    #[wasm_bindgen(unchecked_return_type = "[number, number] | null")]
    pub fn project(&self, point: JsValue) -> Result<JsValue, JsError> {
        let p = xyz("project", &point)?;
        let app = self.shared.app.borrow();
        Ok(app
            .playground
            .screen_position(p, app.viewport())
            .map_or(JsValue::NULL, |s| {
                super::state::numbers(&[f64::from(s.x), f64::from(s.y)])
            }))
    }

    /// The link that restores this scene (robot, env, algo, mode, target, obstacle, seed), as
    /// the "copy link" control writes it.
    pub fn link(&self) -> Result<String, JsError> {
        self.shared
            .app
            .borrow()
            .link()
            .map_err(|e| JsError::new(&js_error(e)))
    }

    /// Benchmark hook: `steps` environment steps with the scene's policy (forward pass, IK,
    /// collision checks), from seeded episodes, each timed with `performance.now()`, and
    /// `plans` plans of exactly 100 steps each. Returns `{ stepMs: [...], batchMs: [...]
    /// (10 steps each), planMs: [...] }`.
    #[wasm_bindgen(
        unchecked_return_type = "{ stepMs: number[]; batchMs: number[]; planMs: number[] }"
    )]
    pub fn benchmark(&self, steps: u32, plans: u32) -> Result<JsValue, JsError> {
        let app = self.shared.app.borrow();
        let policy = app
            .playground
            .policy()
            .ok_or_else(|| JsError::new(&app.playground.no_policy().to_string()))?;
        let now = || app.now();
        let timings = crate::bench::run(policy.planner(), steps as usize, plans as usize, &now)
            .map_err(|e| JsError::new(&e.to_string()))?;
        object(&[
            ("stepMs", super::state::numbers(&timings.step_ms)),
            ("batchMs", super::state::numbers(&timings.batch_ms)),
            ("planMs", super::state::numbers(&timings.plan_ms)),
        ])
        .map_err(|e| JsError::new(&js_error(e)))
    }
}
