//! What a run is: robot, environment, algorithm, preset, seed, environment options and
//! hyperparameter overrides — from flags and/or a TOML file, checked key by key.

use anyhow::{Context, Result};
pub use env::EnvOptions;
use env::{EnvDescriptor, ReachConfig};
use rl::{Algo, AlgoConfig};
use robots::EnvId;
use serde::{Deserialize, Serialize};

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
    /// `paper-code` (default), `paper-table-a1` or `fast`.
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
        Ok(AlgoConfig::resolve(
            rl::config::preset_text(&self.preset)?,
            self.algo()?,
            self.her,
            &self.overrides,
        )?)
    }

    /// The environment settings.
    ///
    /// # Errors
    /// An unknown environment, an impossible value.
    pub fn reach_config(&self) -> Result<ReachConfig> {
        Ok(self.env_options.config(self.env_id()?)?)
    }

    /// The environment as a policy file records it.
    ///
    /// # Errors
    /// An unknown environment.
    pub fn descriptor(&self) -> Result<EnvDescriptor> {
        Ok(EnvDescriptor {
            robot: self.robot.clone(),
            env: self.env_id()?,
            options: self.env_options.clone(),
        })
    }

    /// The `train` command line that trains these settings: every override as `--set`
    /// (`total_timesteps` included), in TOML's spelling, quoted for the shell. (Environment
    /// options other than the defaults have no flags: they are in the run's `run.toml`.)
    pub fn command(&self) -> String {
        self.command_with_urdf(None)
    }

    /// [`RunSettings::command`], naming a robot of your own by the path of its URDF (`--urdf`,
    /// its `reach.toml` beside it) where `urdf` is given.
    pub fn command_with_urdf(&self, urdf: Option<&str>) -> String {
        let robot = match urdf {
            Some(path) => session::RobotArg::Urdf(path),
            None => session::RobotArg::Builtin(&self.robot),
        };
        session::train_command(
            robot,
            &self.env,
            &self.algo,
            self.her,
            &self.preset,
            self.seed,
            &self.overrides,
        )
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

    /// Robot, environment and options from an environment description, with the algorithm's
    /// name (`td3`, `td3_her`, …).
    pub fn from_descriptor(descriptor: &EnvDescriptor, algo: &str) -> Self {
        let (algo, her) = match algo.strip_suffix("_her") {
            Some(a) => (a, true),
            None => (algo, false),
        };
        Self {
            env_options: descriptor.options.clone(),
            her,
            ..Self::new(&descriptor.robot, descriptor.env.as_str(), algo)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::RunSettings;

    #[test]
    fn the_command_carries_every_override() {
        let mut s = RunSettings::new("ur3", "e2", "sac");
        s.her = true;
        s.seed = 3;
        assert_eq!(
            s.command(),
            "cargo run -p train --release -- --robot ur3 --env e2 --algo sac --her \
             --preset paper-code --seed 3"
        );
        s.overrides
            .insert("total_timesteps".into(), toml::Value::Integer(200_000));
        s.overrides
            .insert("target_entropy".into(), toml::Value::Float(-9.0));
        s.overrides.insert(
            "net_arch".into(),
            toml::Value::Array(vec![toml::Value::Integer(64), toml::Value::Integer(64)]),
        );
        let c = s.command();
        for set in [
            " --set 'net_arch=[64, 64]'",
            " --set 'target_entropy=-9.0'",
            " --set 'total_timesteps=200000'",
        ] {
            assert!(c.contains(set), "{c} lacks{set}");
        }
        assert_eq!(c.matches(" --set ").count(), 3, "{c}");
    }
}
