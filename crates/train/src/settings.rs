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

    /// Sets one environment option by its name in `[env_options]` (`failure_penalty`,
    /// `profile`, …), checked as a settings file's would be.
    ///
    /// # Errors
    /// An unknown option, a value of the wrong type.
    pub fn set_env_option(&mut self, key: &str, value: toml::Value) -> Result<()> {
        let mut table =
            toml::Table::try_from(&self.env_options).context("writing the environment options")?;
        table.insert(key.to_owned(), value);
        self.env_options = table
            .try_into()
            .with_context(|| format!("environment option `{key}`"))?;
        Ok(())
    }

    /// The `train` command line that trains these settings: every override as `--set`
    /// (`total_timesteps` included) and every environment option that is not the paper's as
    /// `--env-option`, in TOML's spelling, quoted for the shell.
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
        let mut c = session::train_command(
            robot,
            &self.env,
            &self.algo,
            self.her,
            &self.preset,
            self.seed,
            &self.overrides,
        );
        // Options serialise to plain tables (numbers, strings, booleans).
        let table = |o: &EnvOptions| toml::Table::try_from(o).unwrap_or_default();
        let paper = table(&EnvOptions::default());
        for (k, v) in &table(&self.env_options) {
            if paper.get(k) != Some(v) {
                c.push_str(&format!(
                    " --env-option {}",
                    session::shell_quote(&format!("{k}={v}"))
                ));
            }
        }
        c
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
        assert!(!c.contains("--env-option"), "the paper's options: {c}");
    }

    #[test]
    fn environment_options_are_set_by_name_and_written_when_not_the_papers() {
        let mut s = RunSettings::new("abb_irb_14000_left", "e2", "ddpg");
        s.set_env_option("failure_penalty", toml::Value::Float(1.0))
            .unwrap();
        s.set_env_option("profile", toml::Value::String("quintic".into()))
            .unwrap();
        assert_eq!(s.env_options.failure_penalty, Some(1.0));
        assert_eq!(s.reach_config().unwrap().failure_penalty, Some(1.0));
        let c = s.command();
        for part in [
            " --env-option 'failure_penalty=1.0'",
            " --env-option 'profile=\"quintic\"'",
        ] {
            assert!(c.contains(part), "{c} lacks{part}");
        }
        assert_eq!(c.matches(" --env-option ").count(), 2, "{c}");
        // Unknown names and wrong types are refused, the options untouched.
        let before = s.env_options.clone();
        for (k, v) in [
            ("colour", toml::Value::Integer(1)),
            ("failure_penalty", toml::Value::String("high".into())),
        ] {
            let e = s.set_env_option(k, v).unwrap_err();
            assert!(format!("{e:#}").contains(k), "{e:#}");
        }
        assert_eq!(s.env_options, before);
    }
}
