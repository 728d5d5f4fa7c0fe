//! The description of an environment that travels: what `policy.json` records, what rebuilds
//! the identical environment anywhere (training, evaluation, tests, the page, a worker).

use kinematics::SlerpMode;
use kinematics::trajectory::Profile;
use robots::{EnvId, RobotPackage};
use serde::{Deserialize, Serialize};

use crate::{EnvError, MAX_EPISODE_STEPS, ReachConfig, ReachEnv};

/// The environment's settings beyond robot and environment id, as they are written down (run
/// settings, `policy.json`). Every field has the paper's value by default.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EnvOptions {
    /// Metres per unit action (the paper's runs: 0.04).
    pub action_step_factor: f32,
    /// `lspb` (the paper's text and later code) or `quintic` (its published runs).
    pub profile: Profile,
    /// IK orientation interpolation: `paper` or `shortest`.
    pub slerp: SlerpMode,
    /// Check collisions along each move.
    pub swept_collision_check: bool,
    /// A refused move leaves the robot where it was.
    pub keep_state_on_rejection: bool,
    /// Episode length (default: the reach spec's, 100).
    pub max_episode_steps: Option<u32>,
    /// Reward subtracted at a failed step (default: the reach spec's; 0 in the paper's E1 and
    /// E2). Written only when set, so the paper's descriptions read as before.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub failure_penalty: Option<f32>,
}

impl Default for EnvOptions {
    fn default() -> Self {
        Self::from_config(&ReachConfig::paper(EnvId::E1))
    }
}

impl EnvOptions {
    /// The options of a configuration (its IK and timing beyond the slerp mode are the
    /// paper's; [`EnvOptions::config`] restores them so).
    pub fn from_config(config: &ReachConfig) -> Self {
        Self {
            action_step_factor: config.action_step_factor,
            profile: config.profile,
            slerp: config.ik.slerp,
            swept_collision_check: config.swept_collision_check,
            keep_state_on_rejection: config.keep_state_on_rejection,
            max_episode_steps: config.max_episode_steps,
            failure_penalty: config.failure_penalty,
        }
    }

    /// The configuration of environment `env` with these options.
    ///
    /// # Errors
    /// [`EnvError::InvalidConfig`] for a step factor that is not finite and positive or a step
    /// limit of zero.
    pub fn config(&self, env: EnvId) -> Result<ReachConfig, EnvError> {
        if !(self.action_step_factor.is_finite() && self.action_step_factor > 0.0) {
            return Err(EnvError::InvalidConfig {
                field: "action_step_factor",
                reason: "must be finite and positive",
            });
        }
        if self
            .max_episode_steps
            .is_some_and(|n| n == 0 || n > MAX_EPISODE_STEPS)
        {
            return Err(EnvError::InvalidConfig {
                field: "max_episode_steps",
                reason: "must be 1 to 10000 (MAX_EPISODE_STEPS)",
            });
        }
        if self
            .failure_penalty
            .is_some_and(|p| !(p.is_finite() && p >= 0.0))
        {
            return Err(EnvError::InvalidConfig {
                field: "failure_penalty",
                reason: "must be finite and not negative",
            });
        }
        let mut config = ReachConfig::paper(env);
        config.action_step_factor = self.action_step_factor;
        config.profile = self.profile;
        config.ik.slerp = self.slerp;
        config.swept_collision_check = self.swept_collision_check;
        config.keep_state_on_rejection = self.keep_state_on_rejection;
        config.max_episode_steps = self.max_episode_steps;
        config.failure_penalty = self.failure_penalty;
        Ok(config)
    }
}

/// Robot, environment and options: everything that rebuilds an environment.
///
/// Serialised as `{"robot": "ur3", "env": "e1", "options": {…}}`, the `env` section of
/// `policy.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EnvDescriptor {
    /// Robot id (a built-in robot, or the id of the package given to [`EnvDescriptor::build_with`]).
    pub robot: String,
    /// Which environment of the robot's reach spec.
    pub env: EnvId,
    /// The settings.
    #[serde(default)]
    pub options: EnvOptions,
}

impl EnvDescriptor {
    /// The paper's environment `env` of `robot`.
    pub fn paper(robot: &str, env: EnvId) -> Self {
        Self {
            robot: robot.into(),
            env,
            options: EnvOptions::default(),
        }
    }

    /// Reads the `env` section of a policy file (or any JSON of this shape).
    ///
    /// # Errors
    /// [`EnvError::InvalidDescriptor`] naming what does not fit.
    pub fn from_json(value: &serde_json::Value) -> Result<Self, EnvError> {
        serde_json::from_value(value.clone()).map_err(|e| EnvError::InvalidDescriptor {
            reason: e.to_string(),
        })
    }

    /// As JSON (the `env` section of a policy file).
    pub fn to_json(&self) -> serde_json::Value {
        // A struct of strings, numbers and booleans always serialises.
        serde_json::to_value(self).unwrap_or(serde_json::Value::Null)
    }

    /// The environment's configuration.
    ///
    /// # Errors
    /// As [`EnvOptions::config`].
    pub fn config(&self) -> Result<ReachConfig, EnvError> {
        self.options.config(self.env)
    }

    /// Builds the environment of a built-in robot.
    ///
    /// # Errors
    /// An unknown robot, a spec without the environment, bad options.
    pub fn build(&self) -> Result<ReachEnv, EnvError> {
        ReachEnv::builtin(&self.robot, self.config()?)
    }

    /// Builds the environment for `package` (a robot that is not built in), which must be the
    /// robot the description names.
    ///
    /// # Errors
    /// [`EnvError::InvalidDescriptor`] for another robot's package, else as [`ReachEnv::new`].
    pub fn build_with(&self, package: RobotPackage) -> Result<ReachEnv, EnvError> {
        if package.spec.id != self.robot {
            return Err(EnvError::InvalidDescriptor {
                reason: format!(
                    "the package is robot `{}`, the description names `{}`",
                    package.spec.id, self.robot
                ),
            });
        }
        ReachEnv::new(package, self.config()?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use wasm_bindgen_test::wasm_bindgen_test;

    #[wasm_bindgen_test(unsupported = test)]
    fn the_policy_file_section_round_trips() {
        let json = serde_json::json!({
            "robot": "ur3",
            "env": "e2",
            "options": {
                "action_step_factor": 0.03999999910593033,
                "keep_state_on_rejection": false,
                "max_episode_steps": null,
                "profile": "lspb",
                "slerp": "paper",
                "swept_collision_check": false
            }
        });
        let d = EnvDescriptor::from_json(&json).unwrap();
        assert_eq!(d, EnvDescriptor::paper("ur3", EnvId::E2));
        assert_eq!(d.config().unwrap(), ReachConfig::paper(EnvId::E2));
        assert_eq!(EnvDescriptor::from_json(&d.to_json()).unwrap(), d);
        let env = d.build().unwrap();
        assert_eq!(env.descriptor(), d);
    }

    #[wasm_bindgen_test(unsupported = test)]
    fn options_are_typed_and_checked() {
        let d = EnvDescriptor::from_json(&serde_json::json!({
            "robot": "epson_ls3_b401s", "env": "e1",
            "options": {"profile": "quintic", "slerp": "shortest", "swept_collision_check": true}
        }))
        .unwrap();
        let c = d.config().unwrap();
        assert_eq!(c.profile, Profile::Quintic);
        assert_eq!(c.ik.slerp, SlerpMode::ShortestPath);
        assert!(c.swept_collision_check && !c.keep_state_on_rejection);
        for bad in [
            serde_json::json!({"robot": "ur3", "env": "e-9"}),
            serde_json::json!({"robot": "ur3", "env": "e1", "options": {"profile": "cubic"}}),
            serde_json::json!({"robot": "ur3", "env": "e1", "options": {"colour": 1}}),
            serde_json::json!({"env": "e1"}),
        ] {
            assert!(matches!(
                EnvDescriptor::from_json(&bad),
                Err(EnvError::InvalidDescriptor { .. })
            ));
        }
        // A well-formed name the robot's spec lacks is refused when the env is built.
        let e9 =
            EnvDescriptor::from_json(&serde_json::json!({"robot": "ur3", "env": "e9"})).unwrap();
        let err = e9.build().map(drop).unwrap_err();
        assert!(err.to_string().contains("e9"), "{err}");
        let mut zero = EnvDescriptor::paper("ur3", EnvId::E1);
        zero.options.action_step_factor = 0.0;
        assert!(matches!(zero.build(), Err(EnvError::InvalidConfig { .. })));
        zero.options.action_step_factor = 0.04;
        zero.options.max_episode_steps = Some(0);
        assert!(matches!(zero.build(), Err(EnvError::InvalidConfig { .. })));
        // Past the cap: a description asking for episodes of billions of steps.
        for n in [MAX_EPISODE_STEPS + 1, u32::MAX] {
            zero.options.max_episode_steps = Some(n);
            assert!(matches!(
                zero.build(),
                Err(EnvError::InvalidConfig {
                    field: "max_episode_steps",
                    ..
                })
            ));
        }
        zero.options.max_episode_steps = Some(MAX_EPISODE_STEPS);
        assert!(zero.build().is_ok());
        for bad in [-0.5, f32::NAN, f32::INFINITY] {
            zero.options.failure_penalty = Some(bad);
            assert!(matches!(
                zero.build(),
                Err(EnvError::InvalidConfig {
                    field: "failure_penalty",
                    ..
                })
            ));
        }
        zero.options.failure_penalty = Some(1.0);
        let penalised = zero.build().unwrap();
        assert_eq!(penalised.spec().failure_penalty, 1.0);
        assert_eq!(penalised.descriptor(), zero);
        assert_eq!(
            EnvDescriptor::from_json(&zero.to_json()).unwrap(),
            zero,
            "it travels in policy.json"
        );
        // Unset, it is not written: the paper's descriptions keep their exact keys.
        let paper = EnvDescriptor::paper("ur3", EnvId::E2).to_json();
        assert!(paper["options"].get("failure_penalty").is_none(), "{paper}");
        let other = robots::builtin("abb_irb_120").unwrap();
        assert!(matches!(
            EnvDescriptor::paper("ur3", EnvId::E1).build_with(other),
            Err(EnvError::InvalidDescriptor { .. })
        ));
    }
}
