//! The PyO3 module `reachlab._core`: the Rust env behind `reachlab.ReachEnv` and
//! `reachlab.ReachVectorEnv` (python/reachlab/). Arrays cross as native-endian `float32` bytes
//! (`numpy.frombuffer` on the Python side), which the stable ABI from 3.9 allows and which keeps
//! every bit.

use env::{EnvDescriptor, EnvError, ReachEnv, ReachInfo};
use gym::{BoxSpace, GoalEnv as _, GoalObs};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyByteArray, PyDict};

use crate::{Autoreset, BindError, EnvBatch};

impl From<BindError> for PyErr {
    fn from(e: BindError) -> Self {
        let input = match &e {
            BindError::Env(env) | BindError::InBatch { source: env, .. } => matches!(
                env,
                EnvError::InvalidAction { .. }
                    | EnvError::InvalidDescriptor { .. }
                    | EnvError::InvalidConfig { .. }
                    | EnvError::Spec(_)
                    | EnvError::GoalLength { .. }
            ),
            BindError::Lengths { .. } | BindError::UnknownCause(_) | BindError::Empty => true,
            BindError::NotReset => false,
        };
        if input {
            PyValueError::new_err(e.to_string())
        } else {
            PyRuntimeError::new_err(e.to_string())
        }
    }
}

fn env_err(e: EnvError) -> PyErr {
    BindError::from(e).into()
}

/// Native-endian `f32` values from bytes; a length that is not a multiple of 4 is refused.
fn floats(what: &'static str, bytes: &[u8]) -> Result<Vec<f32>, BindError> {
    if !bytes.len().is_multiple_of(4) {
        return Err(BindError::Lengths {
            what,
            expected: bytes.len() / 4 * 4,
            got: bytes.len(),
        });
    }
    Ok(bytes
        .chunks_exact(4)
        .map(|c| f32::from_ne_bytes([c[0], c[1], c[2], c[3]]))
        .collect())
}

fn push_obs(out: &mut Vec<u8>, obs: &GoalObs) {
    for v in obs
        .observation
        .iter()
        .chain(&obs.achieved_goal)
        .chain(&obs.desired_goal)
    {
        out.extend_from_slice(&v.to_ne_bytes());
    }
}

fn obs_bytes<'py>(py: Python<'py>, obs: &GoalObs) -> Bound<'py, PyByteArray> {
    let mut out = Vec::with_capacity(4 * (obs.observation.len() + 6));
    push_obs(&mut out, obs);
    PyByteArray::new(py, &out)
}

fn info_dict<'py>(py: Python<'py>, info: &ReachInfo) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("is_success", info.is_success)?;
    d.set_item("position_error", info.position_error)?;
    d.set_item("cause", info.cause.map(|c| c.as_str()))?;
    d.set_item("inside_search_box", info.inside_search_box)?;
    Ok(d)
}

fn space(b: &BoxSpace) -> (Vec<f32>, Vec<f32>) {
    (b.low.clone(), b.high.clone())
}

fn descriptor(robot: &str, env: &str, options: Option<&str>) -> PyResult<EnvDescriptor> {
    let options: serde_json::Value = match options {
        Some(text) => serde_json::from_str(text)
            .map_err(|e| PyValueError::new_err(format!("options are not JSON: {e}")))?,
        None => serde_json::json!({}),
    };
    let value = serde_json::json!({"robot": robot, "env": env, "options": options});
    EnvDescriptor::from_json(&value).map_err(env_err)
}

/// One reach environment (`reachlab.ReachEnv` wraps it).
#[pyclass(module = "reachlab._core", name = "Env")]
struct PyEnv {
    env: ReachEnv,
}

#[pymethods]
impl PyEnv {
    /// The built-in robot `robot`'s environment `env` (`e1`, `e2`, `e3`), with the options of
    /// `env::EnvOptions` as a JSON object.
    #[new]
    #[pyo3(signature = (robot, env, options = None))]
    fn new(robot: &str, env: &str, options: Option<&str>) -> PyResult<Self> {
        let d = descriptor(robot, env, options)?;
        Ok(Self {
            env: d.build().map_err(env_err)?,
        })
    }

    /// `{"action": (low, high), "observation": …, "goal": …}`.
    fn spaces<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let s = self.env.spaces();
        let d = PyDict::new(py);
        d.set_item("action", space(&s.action))?;
        d.set_item("observation", space(&s.observation))?;
        d.set_item("goal", space(&s.goal))?;
        Ok(d)
    }

    /// The environment's description (`policy.json`'s `env` section) as JSON.
    fn descriptor(&self) -> String {
        self.env.descriptor().to_json().to_string()
    }

    /// Whether the observation carries the obstacle (centre and radius at `[6:10]`).
    fn observes_obstacle(&self) -> bool {
        self.env.task().observes_obstacle()
    }

    /// The step limit.
    fn max_episode_steps(&self) -> u32 {
        self.env.max_episode_steps()
    }

    /// Starts an episode: `(observation ‖ achieved ‖ desired as float32 bytes, info)`.
    #[pyo3(signature = (seed = None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: Option<u64>,
    ) -> PyResult<(Bound<'py, PyByteArray>, Bound<'py, PyDict>)> {
        let (obs, info) = self.env.reset(seed).map_err(env_err)?;
        Ok((obs_bytes(py, &obs), info_dict(py, &info)?))
    }

    /// One step with a float32 action (bytes): `(observation bytes, reward, terminated,
    /// truncated, info)`.
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        action: &[u8],
    ) -> PyResult<(Bound<'py, PyByteArray>, f32, bool, bool, Bound<'py, PyDict>)> {
        let action = floats("action", action)?;
        let s = self.env.step(&action).map_err(env_err)?;
        Ok((
            obs_bytes(py, &s.obs),
            s.reward,
            s.terminated,
            s.truncated,
            info_dict(py, &s.info)?,
        ))
    }

    /// Rewards of float32 goal batches (bytes, 3 values each), with each transition's cause
    /// and (E3) obstacle (float32 bytes, 4 values each) where given: float32 bytes.
    #[pyo3(signature = (achieved, desired, causes = None, obstacles = None))]
    fn compute_rewards<'py>(
        &self,
        py: Python<'py>,
        achieved: &[u8],
        desired: &[u8],
        causes: Option<Vec<Option<String>>>,
        obstacles: Option<&[u8]>,
    ) -> PyResult<Bound<'py, PyByteArray>> {
        let achieved = floats("achieved goals", achieved)?;
        let desired = floats("desired goals", desired)?;
        let obstacles = obstacles.map(|o| floats("obstacles", o)).transpose()?;
        let causes = causes
            .map(|c| {
                c.iter()
                    .map(|c| c.as_deref().map(crate::parse_cause).transpose())
                    .collect::<Result<Vec<_>, _>>()
            })
            .transpose()?;
        let rewards = crate::compute_rewards(
            &self.env,
            &achieved,
            &desired,
            causes.as_deref(),
            obstacles.as_deref(),
        )?;
        let bytes: Vec<u8> = rewards.iter().flat_map(|r| r.to_ne_bytes()).collect();
        Ok(PyByteArray::new(py, &bytes))
    }
}

/// What one batch step hands back: observations, rewards, flags and info columns.
type BatchOut<'py> = (
    Bound<'py, PyByteArray>,
    Bound<'py, PyByteArray>,
    Vec<bool>,
    Vec<bool>,
    Vec<bool>,
    Vec<Option<&'static str>>,
    Bound<'py, PyByteArray>,
);

/// N reach environments stepped together in Rust (`reachlab.ReachVectorEnv` wraps it).
#[pyclass(module = "reachlab._core", name = "VecEnv")]
struct PyVecEnv {
    batch: EnvBatch,
    /// `SAME_STEP`: the environments the last step reset, with their episodes' last observation
    /// and info.
    finals: Vec<(usize, GoalObs, ReachInfo)>,
}

/// The last step's ended episodes: `(indices, observation bytes, is_success, cause,
/// position_error bytes)`.
type FinalsOut<'py> = (
    Vec<usize>,
    Bound<'py, PyByteArray>,
    Vec<bool>,
    Vec<Option<&'static str>>,
    Bound<'py, PyByteArray>,
);

#[pymethods]
impl PyVecEnv {
    /// `n` environments of one description, stepped on up to `threads` threads, reset
    /// `next_step` (gymnasium's default) or `same_step`.
    #[new]
    #[pyo3(signature = (robot, env, n, options = None, threads = 1, autoreset = "next_step"))]
    fn new(
        robot: &str,
        env: &str,
        n: usize,
        options: Option<&str>,
        threads: usize,
        autoreset: &str,
    ) -> PyResult<Self> {
        let mode = match autoreset {
            "next_step" => Autoreset::NextStep,
            "same_step" => Autoreset::SameStep,
            other => {
                return Err(PyValueError::new_err(format!(
                    "autoreset must be next_step or same_step, not {other:?}"
                )));
            }
        };
        let d = descriptor(robot, env, options)?;
        Ok(Self {
            batch: EnvBatch::new(&d, n)?
                .with_threads(threads)
                .with_autoreset(mode),
            finals: Vec::new(),
        })
    }

    /// The episodes the last step ended and reset (`same_step` only; empty otherwise).
    fn finals<'py>(&self, py: Python<'py>) -> FinalsOut<'py> {
        let (mut obs, mut errors) = (Vec::new(), Vec::new());
        for (_, o, info) in &self.finals {
            push_obs(&mut obs, o);
            errors.extend_from_slice(&info.position_error.to_ne_bytes());
        }
        (
            self.finals.iter().map(|(i, _, _)| *i).collect(),
            PyByteArray::new(py, &obs),
            self.finals.iter().map(|(_, _, i)| i.is_success).collect(),
            self.finals
                .iter()
                .map(|(_, _, i)| i.cause.map(|c| c.as_str()))
                .collect(),
            PyByteArray::new(py, &errors),
        )
    }

    /// Resets every environment (`seeds[i]`, `None` continues its stream): observation bytes
    /// (one row per environment) and the info columns `(is_success, position_error bytes)`.
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seeds: Vec<Option<u64>>,
    ) -> PyResult<(Bound<'py, PyByteArray>, Vec<bool>, Bound<'py, PyByteArray>)> {
        let batch = &mut self.batch;
        let out = py.detach(|| batch.reset(&seeds))?;
        self.finals.clear();
        let (mut obs, mut errors) = (Vec::new(), Vec::new());
        for (o, info) in &out {
            push_obs(&mut obs, o);
            errors.extend_from_slice(&info.position_error.to_ne_bytes());
        }
        let success = out.iter().map(|(_, i)| i.is_success).collect();
        Ok((
            PyByteArray::new(py, &obs),
            success,
            PyByteArray::new(py, &errors),
        ))
    }

    /// Steps every environment with float32 actions (bytes, 3 per environment), without the
    /// GIL: `(observations, rewards, terminated, truncated, is_success, cause, position_error)`.
    fn step<'py>(&mut self, py: Python<'py>, actions: &[u8]) -> PyResult<BatchOut<'py>> {
        let actions = floats("actions", actions)?;
        let batch = &mut self.batch;
        let mut slots = py.detach(|| batch.step(&actions))?;
        self.finals = slots
            .iter_mut()
            .enumerate()
            .filter_map(|(i, s)| s.final_step.take().map(|(o, info)| (i, o, info)))
            .collect();
        let (mut obs, mut rewards, mut errors) = (Vec::new(), Vec::new(), Vec::new());
        for s in &slots {
            push_obs(&mut obs, &s.obs);
            rewards.extend_from_slice(&s.reward.to_ne_bytes());
            errors.extend_from_slice(&s.info.position_error.to_ne_bytes());
        }
        Ok((
            PyByteArray::new(py, &obs),
            PyByteArray::new(py, &rewards),
            slots.iter().map(|s| s.terminated).collect(),
            slots.iter().map(|s| s.truncated).collect(),
            slots.iter().map(|s| s.info.is_success).collect(),
            slots
                .iter()
                .map(|s| s.info.cause.map(|c| c.as_str()))
                .collect(),
            PyByteArray::new(py, &errors),
        ))
    }
}

/// The built-in robots and, for each, its environments: `[(robot, [env, …]), …]`.
#[pyfunction]
fn builtin_envs() -> PyResult<Vec<(String, Vec<String>)>> {
    robots::BUILTIN
        .iter()
        .map(|id| {
            let package = robots::builtin(id).map_err(|e| env_err(e.into()))?;
            let envs = package
                .spec
                .envs()
                .iter()
                .map(|e| e.id.as_str().to_owned())
                .collect();
            Ok(((*id).to_owned(), envs))
        })
        .collect()
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyEnv>()?;
    m.add_class::<PyVecEnv>()?;
    m.add_function(wrap_pyfunction!(builtin_envs, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
