//! What a run is: robot, environment, algorithm, preset, seed, environment options and
//! hyperparameter overrides — from flags and/or a TOML file, checked key by key.

use anyhow::{Context, Result, bail};
use env::ReachConfig;
use kinematics::SlerpMode;
use kinematics::trajectory::Profile;
use rl::{Algo, AlgoConfig};
use robots::EnvId;
use serde::{Deserialize, Serialize};

/// Environment options beyond the robot and E1/E2 (see `env::ReachConfig`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EnvOptions {
    /// Metres per unit action (the paper's runs: 0.04).
    pub action_step_factor: f32,
    /// `lspb` (the paper's text and later code) or `quintic` (its published runs).
    pub profile: String,
    /// IK orientation interpolation: `paper` or `shortest`.
    pub slerp: String,
    /// Check collisions along each move.
    pub swept_collision_check: bool,
    /// A refused move leaves the robot where it was.
    pub keep_state_on_rejection: bool,
    /// Episode length (default: the reach spec's, 100).
    pub max_episode_steps: Option<u32>,
}

impl Default for EnvOptions {
    fn default() -> Self {
        Self {
            action_step_factor: 0.04,
            profile: "lspb".into(),
            slerp: "paper".into(),
            swept_collision_check: false,
            keep_state_on_rejection: false,
            max_episode_steps: None,
        }
    }
}

/// Everything that defines a run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunSettings {
    /// Robot id (`ur3`, …).
    pub robot: String,
    /// `e1` or `e2`.
    pub env: String,
    /// `td3`, `ddpg` or `sac`.
    pub algo: String,
    /// Hindsight Experience Replay.
    #[serde(default)]
    pub her: bool,
    /// `paper-code` (default) or `paper-table-a1`.
    #[serde(default = "default_preset")]
    pub preset: String,
    /// Seed of everything random in the run.
    #[serde(default)]
    pub seed: u64,
    /// Environment options.
    #[serde(default)]
    pub env_options: EnvOptions,
    /// Hyperparameter overrides, SB3's names (`total_timesteps`, `learning_rate`, …).
    #[serde(default)]
    pub overrides: toml::Table,
}

fn default_preset() -> String {
    "paper-code".into()
}

impl RunSettings {
    /// Defaults for a robot/env/algo.
    pub fn new(robot: &str, env: &str, algo: &str) -> Self {
        Self {
            robot: robot.into(),
            env: env.into(),
            algo: algo.into(),
            her: false,
            preset: default_preset(),
            seed: 0,
            env_options: EnvOptions::default(),
            overrides: toml::Table::new(),
        }
    }

    /// Reads a settings file.
    ///
    /// # Errors
    /// Unknown keys, wrong types.
    pub fn from_toml(text: &str) -> Result<Self> {
        toml::from_str(text).context("invalid run settings")
    }

    /// The algorithm.
    ///
    /// # Errors
    /// An unknown name.
    pub fn algo(&self) -> Result<Algo> {
        Ok(self.algo.parse()?)
    }

    /// The environment id.
    ///
    /// # Errors
    /// An unknown name.
    pub fn env_id(&self) -> Result<EnvId> {
        Ok(self.env.parse()?)
    }

    /// `td3`, `td3_her`, … (the paper's naming).
    pub fn algo_name(&self) -> String {
        if self.her {
            format!("{}_her", self.algo)
        } else {
            self.algo.clone()
        }
    }

    /// The resolved hyperparameters.
    ///
    /// # Errors
    /// Unknown preset, unknown key, impossible value.
    pub fn algo_config(&self) -> Result<AlgoConfig> {
        let text = match self.preset.as_str() {
            "paper-code" => rl::config::PAPER_CODE,
            "paper-table-a1" => rl::config::PAPER_TABLE_A1,
            other => bail!("unknown preset `{other}` (paper-code or paper-table-a1)"),
        };
        Ok(AlgoConfig::resolve(
            text,
            self.algo()?,
            self.her,
            &self.overrides,
        )?)
    }

    /// The environment settings.
    ///
    /// # Errors
    /// An unknown profile or slerp mode, or an impossible value.
    pub fn reach_config(&self) -> Result<ReachConfig> {
        let o = &self.env_options;
        let mut config = ReachConfig::paper(self.env_id()?);
        config.action_step_factor = o.action_step_factor;
        config.profile = match o.profile.as_str() {
            "lspb" => Profile::Lspb,
            "quintic" => Profile::Quintic,
            other => bail!("env_options.profile = `{other}`: expected lspb or quintic"),
        };
        config.ik.slerp = match o.slerp.as_str() {
            "paper" => SlerpMode::Paper,
            "shortest" => SlerpMode::ShortestPath,
            other => bail!("env_options.slerp = `{other}`: expected paper or shortest"),
        };
        config.swept_collision_check = o.swept_collision_check;
        config.keep_state_on_rejection = o.keep_state_on_rejection;
        config.max_episode_steps = o.max_episode_steps;
        if !(o.action_step_factor.is_finite() && o.action_step_factor > 0.0) {
            bail!(
                "env_options.action_step_factor = {}: must be positive",
                o.action_step_factor
            );
        }
        Ok(config)
    }

    /// The default run directory name `runs/<robot>__<env>__<algo>__<seed>`.
    pub fn run_name(&self) -> String {
        format!(
            "{}__{}__{}__{}",
            self.robot,
            self.env,
            self.algo_name(),
            self.seed
        )
    }

    /// The environment section of a policy file: enough to rebuild the environment.
    pub fn env_json(&self) -> serde_json::Value {
        serde_json::json!({
            "robot": self.robot,
            "env": self.env,
            "options": self.env_options,
        })
    }

    /// Rebuilds robot, env and options from a policy file's environment section.
    ///
    /// # Errors
    /// A malformed section.
    pub fn from_env_json(value: &serde_json::Value, algo: &str) -> Result<Self> {
        let robot = value["robot"].as_str().context("env.robot")?;
        let env = value["env"].as_str().context("env.env")?;
        let options: EnvOptions =
            serde_json::from_value(value["options"].clone()).context("env.options")?;
        let (algo, her) = match algo.strip_suffix("_her") {
            Some(a) => (a, true),
            None => (algo, false),
        };
        Ok(Self {
            env_options: options,
            her,
            ..Self::new(robot, env, algo)
        })
    }
}
