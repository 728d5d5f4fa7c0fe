//! The download of a policy trained in the tab: a zip of its two files, named after the run,
//! which `train eval` and a drop onto the page both read.

use std::io::{Cursor, Write as _};

use session::{PolicyFiles, SessionSpec};
use thiserror::Error;

/// Why the download could not be written.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum ZipError {
    /// `policy.json` is not a policy description.
    #[error("policy.json: {reason}")]
    Meta {
        /// What is wrong.
        reason: String,
    },
    /// The archive could not be written.
    #[error("zip: {reason}")]
    Write {
        /// What went wrong.
        reason: String,
    },
}

/// The commit the page was built from (`cargo xtask build-web` sets `REACHLAB_GIT_COMMIT`),
/// recorded in the `policy.json` of a policy trained in the tab.
pub const GIT_COMMIT: &str = match option_env!("REACHLAB_GIT_COMMIT") {
    Some(commit) => commit,
    None => "unknown",
};

/// Where the evaluation of a finished run starts: the paper's Tables 5–6 targets (seeds
/// 1000–1099, as `train eval` uses by default).
pub const EVAL_FIRST_SEED: u64 = 1000;
/// Episodes of that evaluation.
pub const EVAL_EPISODES: usize = 100;

/// The download's file name: `reachlab-ur3-e1-td3-fast-seed0-12000.zip`.
pub fn download_name(spec: &SessionSpec, timesteps: u64) -> String {
    let clean = |s: &str| -> String {
        s.chars()
            .map(|c| if c.is_ascii_alphanumeric() { c } else { '_' })
            .collect()
    };
    format!(
        "reachlab-{}-{}-{}-{}-seed{}-{timesteps}.zip",
        clean(&spec.env.robot),
        clean(spec.env.env.as_str()),
        clean(&spec.algo_name()),
        clean(&spec.preset),
        spec.seed
    )
}

/// `policy.json` and the weights, stored (not compressed: the weights do not compress) in a
/// zip at its top level, under the names `policy.json` gives; for a robot that is not built in
/// (`robot`: its URDF and reach-spec texts) also `robot/robot.urdf` and `robot/reach.toml`, the
/// `robot/` folder `train` keeps beside a custom robot's policy.
///
/// # Errors
/// [`ZipError`] for a `policy.json` that is not one, or an archive that cannot be written.
pub fn policy_zip(files: &PolicyFiles, robot: Option<(&str, &str)>) -> Result<Vec<u8>, ZipError> {
    let meta: policy::PolicyMeta =
        serde_json::from_str(&files.json).map_err(|e| ZipError::Meta {
            reason: e.to_string(),
        })?;
    let write = |e: &dyn std::fmt::Display| ZipError::Write {
        reason: e.to_string(),
    };
    let mut zip = ::zip::ZipWriter::new(Cursor::new(Vec::new()));
    let options = ::zip::write::SimpleFileOptions::default()
        .compression_method(::zip::CompressionMethod::Stored);
    let mut entries = vec![
        ("policy.json", files.json.as_bytes()),
        (meta.weights.as_str(), files.weights.as_slice()),
    ];
    if let Some((urdf, toml)) = robot {
        entries.push(("robot/robot.urdf", urdf.as_bytes()));
        entries.push(("robot/reach.toml", toml.as_bytes()));
    }
    for (name, bytes) in entries {
        zip.start_file(name, options).map_err(|e| write(&e))?;
        zip.write_all(bytes).map_err(|e| write(&e))?;
    }
    let out = zip.finish().map_err(|e| write(&e))?;
    Ok(out.into_inner())
}

#[cfg(test)]
mod tests {
    use std::io::Read as _;

    use burn::tensor::Device;
    use wasm_bindgen_test::wasm_bindgen_test;

    use super::*;

    #[wasm_bindgen_test(unsupported = test)]
    fn the_download_is_a_zip_that_loads_as_the_policy() {
        let spec = SessionSpec {
            env: env::EnvDescriptor::paper("ur3", robots::EnvId::E1),
            algo: "td3".into(),
            her: true,
            preset: "fast".into(),
            overrides: toml::from_str("total_timesteps = 150").unwrap(),
            seed: 3,
        };
        assert_eq!(
            download_name(&spec, 150),
            "reachlab-ur3-e1-td3_her-fast-seed3-150.zip"
        );
        let mut s = session::Session::new(spec, &Device::flex().autodiff()).unwrap();
        s.run(150).unwrap();
        let files = s
            .policy_files(serde_json::json!({"trained_in": "test"}), GIT_COMMIT)
            .unwrap();
        let bytes = policy_zip(&files, None).unwrap();
        let mut zip = ::zip::ZipArchive::new(Cursor::new(bytes)).unwrap();
        assert_eq!(zip.len(), 2);
        let mut json = String::new();
        zip.by_name("policy.json")
            .unwrap()
            .read_to_string(&mut json)
            .unwrap();
        let mut weights = Vec::new();
        zip.by_name("actor.bpk")
            .unwrap()
            .read_to_end(&mut weights)
            .unwrap();
        assert_eq!(
            (json.as_str(), &weights),
            (files.json.as_str(), &files.weights)
        );
        let (policy, _) = eval::load_policy(&json, &weights, &Device::flex()).unwrap();
        assert_eq!(policy.meta().algo, "td3_her");
    }
}
