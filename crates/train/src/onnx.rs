//! ONNX export of a policy's actor, for onnxruntime, Unity, ROS or a robot controller.
//!
//! The graph is what [`ActorNet::act`] computes, written with tract-onnx's generated protobuf
//! types (`tract_onnx::pb`) rather than hand-rolled bytes:
//!
//! ```text
//! obs [batch, input_dim] ─(Clip, if the layout clips)─ Gemm ─ Relu ─ … ─ Gemm ─ Tanh ─→ action [batch, actions]
//!                                                                                │
//!                                                      Mul(action_step_factor) ─→ displacement [batch, actions]
//! ```
//!
//! `action` is what the environment takes (in `[-1, 1]`); `displacement` is the tool
//! displacement it commands, in metres (the environment's `action × action_step_factor`, in
//! float32 as it computes it). The model's metadata names every input column
//! (`reachlab.input_columns`), carries the observation layout, the step factor, the weights'
//! SHA-256 and the whole `policy.json` for provenance.
//!
//! [`check`] runs an exported model with tract and compares it with burn on seeded inputs;
//! `train onnx` writes `actor.onnx` beside every policy and checks each.

use std::path::Path;

use anyhow::{Context as _, Result, bail};
use burn::module::Param;
use burn::nn::Linear;
use burn::tensor::{Device, Tensor, TensorData};
use policy::{ActorNet, ObservationLayout, Policy, PolicyMeta};
use prost::Message as _;
use rand::{RngExt as _, SeedableRng as _};
use tract_onnx::pb;
use tract_onnx::prelude::{
    DatumType, Framework as _, InferenceFact, InferenceModelExt as _, IntoRunnable as _, tvec,
};

/// File name of the ONNX actor beside `policy.json`.
pub const ONNX_FILE: &str = "actor.onnx";

/// ONNX IR version written (9: ONNX 1.14, read by onnxruntime ≥ 1.15 and tract).
const IR_VERSION: i64 = 9;
/// Default-domain opset (Gemm, Relu, Tanh, Clip with min/max inputs, Mul: all stable since 13).
const OPSET: i64 = 13;

/// Largest difference between tract's and burn's outputs that [`check`] accepts.
pub const TOLERANCE: f32 = 1e-6;

/// Names of the network's input columns, in order (`achieved_goal.x`, …), for the metadata.
pub fn input_columns(layout: &ObservationLayout) -> Vec<String> {
    let axes = ["x", "y", "z"];
    let goal = |name: &str| -> Vec<String> {
        (0..layout.goal_dim)
            .map(|i| match axes.get(i) {
                Some(a) if layout.goal_dim == 3 => format!("{name}.{a}"),
                _ => format!("{name}[{i}]"),
            })
            .collect()
    };
    // The reach task's observation: tool position and velocity, then (E3) the obstacle sphere.
    let named: &[&str] = &[
        "position.x",
        "position.y",
        "position.z",
        "velocity.x",
        "velocity.y",
        "velocity.z",
        "obstacle.x",
        "obstacle.y",
        "obstacle.z",
        "obstacle.radius",
    ];
    let observation = (0..layout.observation_dim).map(|i| match named.get(i) {
        Some(n) if matches!(layout.observation_dim, 6 | 10) => format!("observation.{n}"),
        _ => format!("observation[{i}]"),
    });
    let mut columns = goal("achieved_goal");
    columns.extend(goal("desired_goal"));
    columns.extend(observation);
    columns
}

/// The step factor (metres per unit action) a policy's environment used, from `policy.json`.
///
/// # Errors
/// When the metadata does not carry a positive finite `env.options.action_step_factor`.
pub fn action_step_factor(meta: &PolicyMeta) -> Result<f32> {
    let factor = meta.env["options"]["action_step_factor"]
        .as_f64()
        .context("policy.json has no env.options.action_step_factor")?;
    // The trainer wrote the environment's float32 factor widened to f64: narrowing is exact.
    #[allow(clippy::cast_possible_truncation)]
    let factor = factor as f32;
    if !(factor.is_finite() && factor > 0.0) {
        bail!("env.options.action_step_factor must be positive, not {factor}");
    }
    Ok(factor)
}

fn floats<const D: usize>(t: Tensor<D>) -> Result<Vec<f32>> {
    t.into_data()
        .try_to_vec::<f32>()
        .map_err(|e| anyhow::anyhow!("reading a parameter: {e:?}"))
}

fn tensor(name: &str, dims: &[usize], data: Vec<f32>) -> pb::TensorProto {
    pb::TensorProto {
        name: name.into(),
        dims: dims.iter().map(|&d| d as i64).collect(),
        data_type: pb::tensor_proto::DataType::Float as i32,
        float_data: data,
        ..Default::default()
    }
}

fn node(op: &str, name: &str, inputs: &[&str], output: &str) -> pb::NodeProto {
    pb::NodeProto {
        op_type: op.into(),
        name: name.into(),
        input: inputs.iter().map(|&s| s.to_owned()).collect(),
        output: vec![output.into()],
        ..Default::default()
    }
}

/// A float tensor value `[batch, width]` with a symbolic batch.
fn value(name: &str, width: usize, doc: &str) -> pb::ValueInfoProto {
    use pb::tensor_shape_proto::{Dimension, dimension};
    let dim = |v| Dimension {
        value: Some(v),
        ..Default::default()
    };
    pb::ValueInfoProto {
        name: name.into(),
        doc_string: doc.into(),
        r#type: Some(pb::TypeProto {
            value: Some(pb::type_proto::Value::TensorType(pb::type_proto::Tensor {
                elem_type: pb::tensor_proto::DataType::Float as i32,
                shape: Some(pb::TensorShapeProto {
                    dim: vec![
                        dim(dimension::Value::DimParam("batch".into())),
                        dim(dimension::Value::DimValue(width as i64)),
                    ],
                }),
            })),
            ..Default::default()
        }),
    }
}

/// The graph under construction: nodes and initializers, each name unique.
struct Graph {
    nodes: Vec<pb::NodeProto>,
    initializers: Vec<pb::TensorProto>,
}

impl Graph {
    /// `Gemm(x, W, b)` with burn's `[d_in, d_out]` weight (no transpose), then `Relu` if asked.
    fn linear(&mut self, layer: &Linear, name: &str, x: &str, relu: bool) -> Result<String> {
        let [d_in, d_out] = layer.weight.val().dims();
        let w = format!("{name}.weight");
        let b = format!("{name}.bias");
        self.initializers
            .push(tensor(&w, &[d_in, d_out], floats(layer.weight.val())?));
        let bias = match &layer.bias {
            Some(bias) => floats(Param::val(bias))?,
            None => vec![0.0; d_out],
        };
        self.initializers.push(tensor(&b, &[d_out], bias));
        let y = format!("{name}.out");
        self.nodes.push(node("Gemm", name, &[x, &w, &b], &y));
        if !relu {
            return Ok(y);
        }
        let r = format!("{name}.relu");
        self.nodes.push(node("Relu", &r, &[&y], &r));
        Ok(r)
    }
}

/// The policy's actor as ONNX bytes (see the module's documentation for the graph).
///
/// # Errors
/// Metadata without a step factor, or parameters burn cannot read back.
pub fn actor_to_onnx(policy: &Policy) -> Result<Vec<u8>> {
    let meta = policy.meta();
    let layout = &meta.observation_layout;
    let factor = action_step_factor(meta)?;
    let mut g = Graph {
        nodes: Vec::new(),
        initializers: Vec::new(),
    };
    let mut x = "obs".to_owned();
    if let Some(c) = layout.clip {
        g.initializers.push(tensor("clip.min", &[], vec![-c]));
        g.initializers.push(tensor("clip.max", &[], vec![c]));
        g.nodes.push(node(
            "Clip",
            "clip",
            &["obs", "clip.min", "clip.max"],
            "clipped",
        ));
        x = "clipped".into();
    }
    let head = match policy.actor() {
        ActorNet::Deterministic(a) => {
            let last = a.net.layers.len().saturating_sub(1);
            for (i, layer) in a.net.layers.iter().enumerate() {
                x = g.linear(layer, &format!("mlp.{i}"), &x, i < last)?;
            }
            x
        }
        // SAC at inference: `tanh(μ(x))`, ReLU after every trunk layer; `log σ` is unused.
        ActorNet::Gaussian(a) => {
            for (i, layer) in a.latent.layers.iter().enumerate() {
                x = g.linear(layer, &format!("latent.{i}"), &x, true)?;
            }
            g.linear(&a.mu, "mu", &x, false)?
        }
    };
    g.nodes.push(node("Tanh", "tanh", &[&head], "action"));
    g.initializers
        .push(tensor("action_step_factor", &[], vec![factor]));
    g.nodes.push(node(
        "Mul",
        "scale",
        &["action", "action_step_factor"],
        "displacement",
    ));
    let actions = meta.network.action_dim;
    let columns = input_columns(layout);
    let graph = pb::GraphProto {
        name: format!("reachlab {} actor", meta.algo),
        node: g.nodes,
        initializer: g.initializers,
        input: vec![value(
            "obs",
            layout.input_dim(),
            &format!(
                "achieved_goal ‖ desired_goal ‖ observation (float32): {}",
                columns.join(", ")
            ),
        )],
        output: vec![
            value(
                "action",
                actions,
                "the environment's action in [-1, 1] (tool displacement / action_step_factor)",
            ),
            value(
                "displacement",
                actions,
                "commanded tool displacement in metres (action × action_step_factor)",
            ),
        ],
        ..Default::default()
    };
    let entry = |key: &str, value: String| pb::StringStringEntryProto {
        key: key.into(),
        value,
    };
    let mut metadata = vec![
        entry("reachlab.input_columns", serde_json::to_string(&columns)?),
        entry(
            "reachlab.observation_layout",
            serde_json::to_string(layout)?,
        ),
        entry("reachlab.action_step_factor", factor.to_string()),
        entry("reachlab.policy", serde_json::to_string(meta)?),
    ];
    if let Some(digest) = &meta.weights_sha256 {
        metadata.push(entry("reachlab.weights_sha256", digest.clone()));
    }
    let model = pb::ModelProto {
        ir_version: IR_VERSION,
        opset_import: vec![pb::OperatorSetIdProto {
            domain: String::new(),
            version: OPSET,
        }],
        producer_name: "reachlab".into(),
        producer_version: env!("CARGO_PKG_VERSION").into(),
        doc_string: format!(
            "reachlab {} actor for {} {} (git {}): input `obs`, outputs `action` and `displacement`",
            meta.algo, meta.env["robot"], meta.env["env"], meta.git_commit
        )
        .replace('"', ""),
        graph: Some(graph),
        metadata_props: metadata,
        ..Default::default()
    };
    Ok(model.encode_to_vec())
}

/// The outputs of an ONNX actor run by tract on `rows` inputs of `input_dim`.
pub struct OnnxOutputs {
    /// `[rows, actions]`, row-major.
    pub action: Vec<f32>,
    /// `[rows, actions]`, row-major.
    pub displacement: Vec<f32>,
}

/// Runs ONNX actor bytes with tract.
///
/// # Errors
/// A model tract cannot read or run, or inputs of the wrong length.
pub fn run_tract(bytes: &[u8], inputs: &[f32], input_dim: usize) -> Result<OnnxOutputs> {
    if input_dim == 0 || !inputs.len().is_multiple_of(input_dim) {
        bail!("{} inputs do not form rows of {input_dim}", inputs.len());
    }
    let rows = inputs.len() / input_dim;
    let model = tract_onnx::onnx()
        .model_for_read(&mut &bytes[..])
        .context("tract reading the ONNX model")?
        .with_input_fact(
            0,
            InferenceFact::dt_shape(DatumType::F32, tvec![rows, input_dim]),
        )?
        .into_optimized()
        .context("tract optimising the model")?
        .into_runnable()?;
    let input = tract_onnx::prelude::Tensor::from_shape(&[rows, input_dim], inputs)?;
    let out = model
        .run(tvec![input.into()])
        .context("tract running the model")?;
    let [action, displacement] = out.as_slice() else {
        bail!("the model has {} outputs, not 2", out.len());
    };
    Ok(OnnxOutputs {
        action: action
            .to_plain_array_view::<f32>()?
            .iter()
            .copied()
            .collect(),
        displacement: displacement
            .to_plain_array_view::<f32>()?
            .iter()
            .copied()
            .collect(),
    })
}

/// Seeded check inputs: `rows` of uniform values in `[-1, 1]` (the scale of positions, goals
/// and velocities), every eighth row scaled by 10 to drive the network into saturation.
pub fn check_inputs(input_dim: usize, rows: usize, seed: u64) -> Vec<f32> {
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    (0..rows)
        .flat_map(|r| {
            let scale = if r % 8 == 7 { 10.0 } else { 1.0 };
            (0..input_dim)
                .map(|_| scale * rng.random_range(-1.0f32..=1.0))
                .collect::<Vec<_>>()
        })
        .collect()
}

/// burn's actions for rows of network inputs (before the layout's clipping: it is applied
/// here as [`Policy::act`] applies it).
///
/// # Errors
/// Inputs burn cannot read back.
pub fn burn_actions(policy: &Policy, inputs: &[f32]) -> Result<Vec<f32>> {
    let layout = &policy.meta().observation_layout;
    let d = layout.input_dim();
    let mut x = inputs.to_vec();
    layout.clip_in_place(&mut x);
    let x = Tensor::<2>::from_data(TensorData::new(x, [inputs.len() / d, d]), &Device::flex());
    policy
        .actor()
        .act(x)
        .into_data()
        .try_to_vec::<f32>()
        .map_err(|e| anyhow::anyhow!("reading burn's actions: {e:?}"))
}

/// How far an ONNX export is from burn.
#[derive(Debug, Clone, Copy, serde::Serialize)]
pub struct Check {
    /// Input rows compared.
    pub rows: usize,
    /// Largest `|action_onnx − action_burn|`.
    pub max_action_error: f32,
    /// Largest `|displacement_onnx − action_burn × factor|` (metres).
    pub max_displacement_error: f32,
}

/// Runs `bytes` with tract on [`check_inputs`] and compares with burn's actions.
///
/// # Errors
/// A model that does not run, or differs from burn by more than [`TOLERANCE`].
pub fn check(policy: &Policy, bytes: &[u8], rows: usize, seed: u64) -> Result<Check> {
    let d = policy.meta().observation_layout.input_dim();
    let factor = action_step_factor(policy.meta())?;
    let inputs = check_inputs(d, rows, seed);
    let onnx = run_tract(bytes, &inputs, d)?;
    let burn = burn_actions(policy, &inputs)?;
    if onnx.action.len() != burn.len() || onnx.displacement.len() != burn.len() {
        bail!(
            "ONNX gave {} actions, burn {}",
            onnx.action.len(),
            burn.len()
        );
    }
    let max = |a: &[f32], b: &mut dyn Iterator<Item = f32>| {
        a.iter()
            .zip(b)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0f32, f32::max)
    };
    let out = Check {
        rows,
        max_action_error: max(&onnx.action, &mut burn.iter().copied()),
        max_displacement_error: max(&onnx.displacement, &mut burn.iter().map(|a| a * factor)),
    };
    // NaN compares false: a NaN anywhere fails the check.
    if !(out.max_action_error <= TOLERANCE && out.max_displacement_error <= TOLERANCE * factor) {
        bail!(
            "the ONNX actor differs from burn's: {:e} in actions, {:e} m in displacement",
            out.max_action_error,
            out.max_displacement_error
        );
    }
    Ok(out)
}

/// Exports the policy in `dir` to `dir/actor.onnx` and checks it against burn.
///
/// # Errors
/// A policy that does not load, an export that fails [`check`], or a write error.
pub fn write_beside(dir: &Path) -> Result<Check> {
    write(dir, &dir.join(ONNX_FILE))
}

/// Exports the policy in `dir` to the file `dest` and checks it against burn (256 seeded rows).
///
/// # Errors
/// A policy that does not load, an export that fails [`check`], or a write error.
pub fn write(dir: &Path, dest: &Path) -> Result<Check> {
    let policy = Policy::load_dir(dir, &Device::flex())
        .with_context(|| format!("loading the policy in {}", dir.display()))?;
    let bytes = actor_to_onnx(&policy)?;
    let check = check(&policy, &bytes, 256, 0)
        .with_context(|| format!("checking the ONNX export of {}", dir.display()))?;
    if let Some(parent) = dest.parent() {
        std::fs::create_dir_all(parent)
            .with_context(|| format!("creating {}", parent.display()))?;
    }
    crate::run::write_atomic(dest, &bytes)?;
    Ok(check)
}

/// Every folder under `root` holding a `policy.json`, sorted (the pretrained tree's policies).
///
/// # Errors
/// An unreadable folder.
pub fn policy_dirs(root: &Path) -> Result<Vec<std::path::PathBuf>> {
    let mut found = Vec::new();
    let mut stack = vec![root.to_path_buf()];
    while let Some(dir) = stack.pop() {
        if dir.join("policy.json").is_file() {
            found.push(dir.clone());
        }
        for entry in
            std::fs::read_dir(&dir).with_context(|| format!("reading {}", dir.display()))?
        {
            let path = entry?.path();
            if path.is_dir() {
                stack.push(path);
            }
        }
    }
    found.sort();
    Ok(found)
}

/// Seeded inputs and burn's actions for one exported policy, for other ONNX runtimes to
/// compare against (the Python tests run them through onnxruntime).
#[derive(Debug, Clone, serde::Serialize)]
pub struct Case {
    /// The ONNX file.
    pub onnx: std::path::PathBuf,
    /// Network inputs per row.
    pub input_dim: usize,
    /// Actions per row.
    pub action_dim: usize,
    /// The step factor `displacement = action × factor` uses.
    pub action_step_factor: f32,
    /// `[rows, input_dim]`, row-major.
    pub inputs: Vec<f32>,
    /// burn's actions, `[rows, action_dim]`.
    pub action: Vec<f32>,
}

/// The [`Case`] of the policy in `dir` exported to `onnx` (64 rows, seed 1, unlike
/// [`write`]'s own check).
///
/// # Errors
/// A policy that does not load.
pub fn case(dir: &Path, onnx: &Path) -> Result<Case> {
    let policy = Policy::load_dir(dir, &Device::flex())
        .with_context(|| format!("loading the policy in {}", dir.display()))?;
    let meta = policy.meta();
    let input_dim = meta.observation_layout.input_dim();
    let inputs = check_inputs(input_dim, 64, 1);
    Ok(Case {
        onnx: onnx.to_path_buf(),
        input_dim,
        action_dim: meta.network.action_dim,
        action_step_factor: action_step_factor(meta)?,
        action: burn_actions(&policy, &inputs)?,
        inputs,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn policy(kind: &str, hidden: Vec<usize>, clip: Option<f32>) -> Policy {
        policy_seeded(kind, hidden, clip, 3)
    }

    fn policy_seeded(kind: &str, hidden: Vec<usize>, clip: Option<f32>, seed: u64) -> Policy {
        let meta = serde_json::json!({
            "format": policy::POLICY_FORMAT,
            "algo": "td3",
            "network": {"kind": kind, "input_dim": 12, "action_dim": 3, "hidden": hidden},
            "observation_layout": {"goal_dim": 3, "observation_dim": 6, "clip": clip},
            "weights": "actor.bpk",
            "env": {"robot": "ur3", "env": "e1", "options": {"action_step_factor": 0.04f32}},
            "recipe": {},
            "git_commit": "test",
            "evaluation": {},
        });
        let config: policy::NetworkConfig =
            serde_json::from_value(meta["network"].clone()).unwrap();
        let actor = ActorNet::new(&config, &Device::flex(), seed).unwrap();
        Policy::from_parts(
            &meta.to_string(),
            &actor.to_bytes().unwrap(),
            &Device::flex(),
        )
        .unwrap()
    }

    #[test]
    fn every_actor_kind_round_trips_through_tract() {
        for (kind, hidden, clip) in [
            ("deterministic", vec![64, 64, 64], None),
            ("deterministic", vec![], None),
            ("gaussian", vec![32, 16], None),
            ("gaussian", vec![], Some(1.0)),
            ("deterministic", vec![8], Some(0.5)),
        ] {
            let p = policy(kind, hidden.clone(), clip);
            let bytes = actor_to_onnx(&p).unwrap();
            let c = check(&p, &bytes, 64, 1).unwrap();
            assert_eq!(c.rows, 64);
            assert!(c.max_action_error <= TOLERANCE, "{kind} {hidden:?}: {c:?}");
        }
    }

    #[test]
    fn clipping_is_inside_the_graph() {
        // Inputs far outside the clip give the actions of the clipped inputs.
        let p = policy("deterministic", vec![16], Some(0.5));
        let bytes = actor_to_onnx(&p).unwrap();
        let wide: Vec<f32> = (0..12).map(|i| 5.0 * (i as f32 - 6.0)).collect();
        let clipped: Vec<f32> = wide.iter().map(|v| v.clamp(-0.5, 0.5)).collect();
        let a = run_tract(&bytes, &wide, 12).unwrap().action;
        let b = run_tract(&bytes, &clipped, 12).unwrap().action;
        assert_eq!(a, b);
    }

    #[test]
    fn a_wrong_model_fails_the_check() {
        let p = policy("deterministic", vec![16, 16], None);
        let other = policy_seeded("deterministic", vec![16, 16], None, 4);
        let bytes = actor_to_onnx(&other).unwrap();
        let err = check(&p, &bytes, 16, 0).unwrap_err().to_string();
        assert!(err.contains("differs from burn"), "{err}");
        assert!(run_tract(b"not a model", &[0.0; 12], 12).is_err());
        assert!(run_tract(&bytes, &[0.0; 11], 12).is_err());
    }

    #[test]
    fn metadata_names_the_columns() {
        let reach = ObservationLayout::reach();
        let c = input_columns(&reach);
        assert_eq!(c.len(), 12);
        assert_eq!(c[0], "achieved_goal.x");
        assert_eq!(c[5], "desired_goal.z");
        assert_eq!(c[11], "observation.velocity.z");
        let e3 = ObservationLayout {
            observation_dim: 10,
            ..reach.clone()
        };
        assert_eq!(input_columns(&e3)[15], "observation.obstacle.radius");
        let odd = ObservationLayout {
            goal_dim: 2,
            observation_dim: 4,
            clip: None,
        };
        assert_eq!(
            input_columns(&odd),
            [
                "achieved_goal[0]",
                "achieved_goal[1]",
                "desired_goal[0]",
                "desired_goal[1]",
                "observation[0]",
                "observation[1]",
                "observation[2]",
                "observation[3]"
            ]
        );
        let p = policy("deterministic", vec![8], None);
        let model = pb::ModelProto::decode(&actor_to_onnx(&p).unwrap()[..]).unwrap();
        let keys: Vec<&str> = model
            .metadata_props
            .iter()
            .map(|e| e.key.as_str())
            .collect();
        assert!(keys.contains(&"reachlab.input_columns"), "{keys:?}");
        assert!(keys.contains(&"reachlab.policy"), "{keys:?}");
        assert_eq!(model.opset_import[0].version, OPSET);
    }
}
