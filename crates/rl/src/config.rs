//! Hyperparameters with Stable-Baselines3's names, resolved from layered preset files.
//!
//! A preset (`presets/*.toml`) has a `[common]` table, one table per algorithm (`[td3]`,
//! `[ddpg]`, `[sac]`), a `[her]` table and optional `[<algo>_her]` tables. For an algorithm with or
//! without HER, the tables are applied in that order, then the caller's overrides. Every key is
//! checked: an unknown key or an impossible value is an error that names it.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};
use thiserror::Error;
use toml::{Table, Value};

/// The preset that reproduces what the paper's code ran (the default).
pub const PAPER_CODE: &str = include_str!("../presets/paper-code.toml");
/// The preset with the paper's Table A1 values (OpenAI Baselines' HER defaults).
pub const PAPER_TABLE_A1: &str = include_str!("../presets/paper-table-a1.toml");
/// A preset of our own for training in a browser tab: small networks, found by measurement
/// (see the file).
pub const FAST: &str = include_str!("../presets/fast.toml");
/// Every preset's name, the default first.
pub const PRESETS: [&str; 3] = ["paper-code", "paper-table-a1", "fast"];

/// The text of the preset `name` (one of [`PRESETS`]).
///
/// # Errors
/// [`ConfigError::UnknownPreset`].
pub fn preset_text(name: &str) -> Result<&'static str, ConfigError> {
    match name {
        "paper-code" => Ok(PAPER_CODE),
        "paper-table-a1" => Ok(PAPER_TABLE_A1),
        "fast" => Ok(FAST),
        _ => Err(ConfigError::UnknownPreset {
            name: name.to_owned(),
        }),
    }
}

/// The most transitions a replay buffer may hold: ten times the paper's (and SB3's) 10^6. The
/// buffer grows as it fills; at this cap it holds ≈ 2 GB (an E3 transition is ≈ 0.2 kB), more
/// than a tab's wasm memory (4 GiB of address space) can spare twice, so a larger `buffer_size`
/// is refused when the configuration is read, not hours into a run.
pub const MAX_BUFFER_SIZE: usize = 10_000_000;
/// The most hidden layers `net_arch` may list.
pub const MAX_NET_DEPTH: usize = 16;
/// The widest hidden layer `net_arch` may list. (The whole actor must also stay within
/// [`policy::MAX_ACTOR_PARAMETERS`], so that every trained policy can be loaded again: the
/// trainer checks that once it knows the observation's size.)
pub const MAX_NET_WIDTH: usize = 4096;
/// The most environment steps one run may take (10^9: about four months at E3's ≈ 100 steps/s).
pub const MAX_TOTAL_TIMESTEPS: u64 = 1_000_000_000;

/// Why a configuration was refused.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum ConfigError {
    /// Not TOML, or a key this crate does not know, or a value of the wrong type.
    #[error("invalid configuration{}: {message}", if table.is_empty() { String::new() } else { format!(" in [{table}]") })]
    Parse {
        /// The table being read.
        table: String,
        /// What the parser said (it names the key).
        message: String,
    },
    /// A required key is missing after all layers were applied.
    #[error("configuration key `{key}` is missing")]
    Missing {
        /// The key.
        key: &'static str,
    },
    /// A value is out of range.
    #[error("configuration key `{key}` = {value}: {reason}")]
    Invalid {
        /// The key.
        key: &'static str,
        /// The value as written.
        value: String,
        /// What is allowed.
        reason: &'static str,
    },
    /// No such preset.
    #[error("unknown preset `{name}` (paper-code, paper-table-a1 or fast)")]
    UnknownPreset {
        /// The name.
        name: String,
    },
    /// No such algorithm.
    #[error("unknown algorithm `{name}` (td3, ddpg or sac)")]
    UnknownAlgo {
        /// The name.
        name: String,
    },
}

/// The learning algorithm.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Algo {
    /// Twin Delayed DDPG (Fujimoto et al. 2018).
    Td3,
    /// Deep Deterministic Policy Gradient (Lillicrap et al. 2016): TD3 with one critic, no target
    /// smoothing, no delay.
    Ddpg,
    /// Soft Actor-Critic (Haarnoja et al. 2018), automatic entropy tuning.
    Sac,
}

impl Algo {
    /// `td3`, `ddpg` or `sac`.
    pub fn as_str(&self) -> &'static str {
        match self {
            Algo::Td3 => "td3",
            Algo::Ddpg => "ddpg",
            Algo::Sac => "sac",
        }
    }
}

impl fmt::Display for Algo {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl FromStr for Algo {
    type Err = ConfigError;
    fn from_str(s: &str) -> Result<Self, ConfigError> {
        match s.to_ascii_lowercase().as_str() {
            "td3" => Ok(Algo::Td3),
            "ddpg" => Ok(Algo::Ddpg),
            "sac" => Ok(Algo::Sac),
            _ => Err(ConfigError::UnknownAlgo { name: s.to_owned() }),
        }
    }
}

/// HER's goal selection strategy (SB3's `goal_selection_strategy`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum GoalSelection {
    /// A goal achieved later in the same episode (or at this very step).
    Future,
    /// The goal achieved at the end of the episode.
    Final,
    /// A goal achieved anywhere in the episode.
    Episode,
}

/// Hindsight Experience Replay settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct HerConfig {
    /// Virtual goals per real transition (`k`); the share of relabelled samples is
    /// `1 − 1 / (k + 1)`.
    pub n_sampled_goal: usize,
    /// How relabelled goals are chosen.
    pub goal_selection_strategy: GoalSelection,
}

impl HerConfig {
    /// The share of relabelled samples in a batch, `1 − 1 / (k + 1)` (0.8 for `k = 4`).
    pub fn her_ratio(&self) -> f64 {
        1.0 - 1.0 / (self.n_sampled_goal as f64 + 1.0)
    }
}

/// SAC's entropy coefficient.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum EntCoef {
    /// Learned, starting from `init` (SB3 `ent_coef = "auto"`).
    Auto {
        /// Initial value.
        init: f32,
    },
    /// Fixed.
    Fixed(f32),
}

/// A fully resolved configuration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AlgoConfig {
    /// The algorithm.
    pub algo: Algo,
    /// HER, if used.
    pub her: Option<HerConfig>,
    /// Adam learning rate of actor, critics and (SAC) the entropy coefficient.
    pub learning_rate: f64,
    /// If set, the learning rate at the last step: it falls linearly from `learning_rate` at
    /// step 0 to this at `total_timesteps` (SB3's linear schedule, a recipe of our own; the paper
    /// keeps it constant, `None`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub learning_rate_final: Option<f64>,
    /// Replay capacity in transitions.
    pub buffer_size: usize,
    /// Steps of uniformly random actions before learning starts.
    pub learning_starts: u64,
    /// Minibatch size.
    pub batch_size: usize,
    /// Polyak coefficient of the target networks (`θ' ← (1 − τ) θ' + τ θ`).
    pub tau: f32,
    /// Discount.
    pub gamma: f32,
    /// Environment steps between training phases.
    pub train_freq: u64,
    /// Gradient steps per training phase.
    pub gradient_steps: usize,
    /// Standard deviation of the Gaussian exploration noise added to actions.
    pub action_noise_std: f32,
    /// If set, the exploration noise's standard deviation at the last step: it falls linearly
    /// from `action_noise_std` at step 0 to this at `total_timesteps` (a recipe of our own; the
    /// paper and SB3 keep it constant, `None`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub action_noise_final_std: Option<f32>,
    /// Hidden widths of actor and critics.
    pub net_arch: Vec<usize>,
    /// Training length.
    pub total_timesteps: u64,
    /// Adam's ε (PyTorch's default 1e-8; burn's default differs).
    pub adam_epsilon: f32,
    /// Coefficient of the action L2 penalty in the actor loss (Table A1: 1.0; SB3: none).
    pub action_l2: f32,
    /// Probability of a uniformly random action while training (Table A1: 0.3; SB3: none).
    pub random_eps: f32,
    /// Clip network inputs to `[-c, c]` (Table A1: 1; SB3: none).
    pub obs_clip: Option<f32>,
    /// TD3/DDPG: actor and target updates every `policy_delay` critic updates.
    pub policy_delay: u64,
    /// TD3: standard deviation of the target policy smoothing noise.
    pub target_policy_noise: f32,
    /// TD3: clip of the target policy smoothing noise.
    pub target_noise_clip: f32,
    /// Number of critics (TD3 and SAC take the minimum of the targets).
    pub n_critics: usize,
    /// SAC: the entropy coefficient.
    pub ent_coef: EntCoef,
    /// SAC: target entropy (`None`: `−dim(actions)`).
    pub target_entropy: Option<f32>,
    /// SAC: critic target updates every this many gradient steps.
    pub target_update_interval: u64,
}

#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields)]
struct Layer {
    learning_rate: Option<f64>,
    learning_rate_final: Option<f64>,
    buffer_size: Option<usize>,
    learning_starts: Option<u64>,
    batch_size: Option<usize>,
    tau: Option<f32>,
    gamma: Option<f32>,
    train_freq: Option<u64>,
    gradient_steps: Option<usize>,
    action_noise_std: Option<f32>,
    action_noise_final_std: Option<f32>,
    net_arch: Option<Vec<usize>>,
    total_timesteps: Option<u64>,
    adam_epsilon: Option<f32>,
    action_l2: Option<f32>,
    random_eps: Option<f32>,
    obs_clip: Option<f32>,
    policy_delay: Option<u64>,
    target_policy_noise: Option<f32>,
    target_noise_clip: Option<f32>,
    n_critics: Option<usize>,
    ent_coef: Option<Value>,
    ent_coef_init: Option<f32>,
    target_entropy: Option<Value>,
    target_update_interval: Option<u64>,
    n_sampled_goal: Option<usize>,
    goal_selection_strategy: Option<GoalSelection>,
}

macro_rules! merge {
    ($into:ident, $from:ident; $($field:ident),*) => {
        $( if $from.$field.is_some() { $into.$field = $from.$field; } )*
    };
}

impl Layer {
    fn apply(&mut self, other: Layer) {
        merge!(self, other; learning_rate, learning_rate_final, buffer_size, learning_starts, batch_size, tau, gamma,
            train_freq, gradient_steps, action_noise_std, action_noise_final_std, net_arch, total_timesteps, adam_epsilon,
            action_l2, random_eps, obs_clip, policy_delay, target_policy_noise, target_noise_clip,
            n_critics, ent_coef, ent_coef_init, target_entropy, target_update_interval,
            n_sampled_goal, goal_selection_strategy);
    }
}

fn layer(table: &str, value: Option<&Value>) -> Result<Layer, ConfigError> {
    match value {
        None => Ok(Layer::default()),
        Some(v) => Layer::deserialize(v.clone()).map_err(|e| ConfigError::Parse {
            table: table.to_owned(),
            message: e.to_string(),
        }),
    }
}

fn need<T>(key: &'static str, v: Option<T>) -> Result<T, ConfigError> {
    v.ok_or(ConfigError::Missing { key })
}

fn check(
    key: &'static str,
    ok: bool,
    value: impl fmt::Display,
    reason: &'static str,
) -> Result<(), ConfigError> {
    if ok {
        Ok(())
    } else {
        Err(ConfigError::Invalid {
            key,
            value: value.to_string(),
            reason,
        })
    }
}

impl AlgoConfig {
    /// The learning rate of the training phase at `num_timesteps`: `learning_rate`, or, with
    /// `learning_rate_final`, falling linearly from `learning_rate` at step 0 to that at
    /// `total_timesteps` and held there after (SB3's `get_linear_fn`).
    pub fn learning_rate_at(&self, num_timesteps: u64) -> f64 {
        let Some(last) = self.learning_rate_final else {
            return self.learning_rate;
        };
        let progress = (num_timesteps as f64 / self.total_timesteps.max(1) as f64).min(1.0);
        self.learning_rate + (last - self.learning_rate) * progress
    }

    /// Resolves a preset by name (one of [`PRESETS`]).
    ///
    /// # Errors
    /// An unknown preset, or as [`AlgoConfig::resolve`].
    pub fn preset(name: &str, algo: Algo, her: bool) -> Result<Self, ConfigError> {
        Self::resolve(preset_text(name)?, algo, her, &Table::new())
    }

    /// Resolves a preset text for `algo` (with HER if `her`), then `overrides` (keys of the
    /// same names as the preset's).
    ///
    /// # Errors
    /// [`ConfigError`] naming the unknown key, missing key or impossible value.
    pub fn resolve(
        preset: &str,
        algo: Algo,
        her: bool,
        overrides: &Table,
    ) -> Result<Self, ConfigError> {
        let doc: Table = toml::from_str(preset).map_err(|e| ConfigError::Parse {
            table: String::new(),
            message: e.to_string(),
        })?;
        let allowed = [
            "common", "td3", "ddpg", "sac", "her", "td3_her", "ddpg_her", "sac_her",
        ];
        if let Some(unknown) = doc.keys().find(|k| !allowed.contains(&k.as_str())) {
            return Err(ConfigError::Parse {
                table: unknown.clone(),
                message: format!("unknown table `{unknown}` (expected one of {allowed:?})"),
            });
        }
        let mut l = layer("common", doc.get("common"))?;
        l.apply(layer(algo.as_str(), doc.get(algo.as_str()))?);
        if her {
            l.apply(layer("her", doc.get("her"))?);
            let key = format!("{algo}_her");
            l.apply(layer(&key, doc.get(&key))?);
        }
        l.apply(layer("overrides", Some(&Value::Table(overrides.clone())))?);
        Self::from_layer(l, algo, her)
    }

    fn from_layer(l: Layer, algo: Algo, her: bool) -> Result<Self, ConfigError> {
        let ent_coef = match l.ent_coef {
            None => EntCoef::Auto {
                init: l.ent_coef_init.unwrap_or(1.0),
            },
            Some(Value::String(s)) if s == "auto" => EntCoef::Auto {
                init: l.ent_coef_init.unwrap_or(1.0),
            },
            Some(Value::Float(f)) => EntCoef::Fixed(f as f32),
            Some(Value::Integer(i)) => EntCoef::Fixed(i as f32),
            Some(other) => {
                return Err(ConfigError::Invalid {
                    key: "ent_coef",
                    value: other.to_string(),
                    reason: "\"auto\" or a positive number",
                });
            }
        };
        let target_entropy = match l.target_entropy {
            None => None,
            Some(Value::String(s)) if s == "auto" => None,
            Some(Value::Float(f)) => Some(f as f32),
            Some(Value::Integer(i)) => Some(i as f32),
            Some(other) => {
                return Err(ConfigError::Invalid {
                    key: "target_entropy",
                    value: other.to_string(),
                    reason: "\"auto\" or a number",
                });
            }
        };
        let her = if her {
            Some(HerConfig {
                n_sampled_goal: need("n_sampled_goal", l.n_sampled_goal)?,
                goal_selection_strategy: need(
                    "goal_selection_strategy",
                    l.goal_selection_strategy,
                )?,
            })
        } else {
            None
        };
        let obs_clip = l.obs_clip.filter(|&c| c != 0.0);
        let c = Self {
            algo,
            her,
            learning_rate: need("learning_rate", l.learning_rate)?,
            learning_rate_final: l.learning_rate_final,
            buffer_size: need("buffer_size", l.buffer_size)?,
            learning_starts: need("learning_starts", l.learning_starts)?,
            batch_size: need("batch_size", l.batch_size)?,
            tau: need("tau", l.tau)?,
            gamma: need("gamma", l.gamma)?,
            train_freq: need("train_freq", l.train_freq)?,
            gradient_steps: need("gradient_steps", l.gradient_steps)?,
            action_noise_std: need("action_noise_std", l.action_noise_std)?,
            action_noise_final_std: l.action_noise_final_std,
            net_arch: need("net_arch", l.net_arch)?,
            total_timesteps: need("total_timesteps", l.total_timesteps)?,
            adam_epsilon: l.adam_epsilon.unwrap_or(1e-8),
            action_l2: l.action_l2.unwrap_or(0.0),
            random_eps: l.random_eps.unwrap_or(0.0),
            obs_clip,
            policy_delay: l.policy_delay.unwrap_or(1),
            target_policy_noise: l.target_policy_noise.unwrap_or(0.0),
            target_noise_clip: l.target_noise_clip.unwrap_or(0.0),
            n_critics: need("n_critics", l.n_critics)?,
            ent_coef,
            target_entropy,
            target_update_interval: l.target_update_interval.unwrap_or(1),
        };
        c.validate()?;
        Ok(c)
    }

    /// Checks every value's range.
    ///
    /// # Errors
    /// [`ConfigError::Invalid`] naming the first bad key.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let lr = self.learning_rate;
        check(
            "learning_rate",
            lr.is_finite() && lr > 0.0,
            lr,
            "must be positive",
        )?;
        if let Some(f) = self.learning_rate_final {
            check(
                "learning_rate_final",
                f.is_finite() && f > 0.0,
                f,
                "must be positive",
            )?;
        }
        check(
            "batch_size",
            self.batch_size > 0,
            self.batch_size,
            "must be at least 1",
        )?;
        check(
            "buffer_size",
            self.buffer_size >= self.batch_size,
            self.buffer_size,
            "must hold at least one batch",
        )?;
        check(
            "tau",
            self.tau > 0.0 && self.tau <= 1.0,
            self.tau,
            "must lie in (0, 1]",
        )?;
        check(
            "gamma",
            (0.0..=1.0).contains(&self.gamma),
            self.gamma,
            "must lie in [0, 1]",
        )?;
        check(
            "train_freq",
            self.train_freq > 0,
            self.train_freq,
            "must be at least 1",
        )?;
        check(
            "gradient_steps",
            self.gradient_steps > 0,
            self.gradient_steps,
            "must be at least 1",
        )?;
        check(
            "action_noise_std",
            self.action_noise_std.is_finite() && self.action_noise_std >= 0.0,
            self.action_noise_std,
            "must be non-negative",
        )?;
        if let Some(f) = self.action_noise_final_std {
            check(
                "action_noise_final_std",
                f.is_finite() && f >= 0.0,
                f,
                "must be non-negative",
            )?;
        }
        check(
            "buffer_size",
            self.buffer_size <= MAX_BUFFER_SIZE,
            self.buffer_size,
            "may be at most MAX_BUFFER_SIZE = 10,000,000 transitions",
        )?;
        check(
            "net_arch",
            !self.net_arch.is_empty() && !self.net_arch.contains(&0),
            format!("{:?}", self.net_arch),
            "needs at least one positive width",
        )?;
        check(
            "net_arch",
            self.net_arch.len() <= MAX_NET_DEPTH
                && self.net_arch.iter().all(|&w| w <= MAX_NET_WIDTH),
            format!("{:?}", self.net_arch),
            "may have at most MAX_NET_DEPTH = 16 layers of at most MAX_NET_WIDTH = 4096 units",
        )?;
        check(
            "total_timesteps",
            self.total_timesteps > 0,
            self.total_timesteps,
            "must be at least 1",
        )?;
        check(
            "total_timesteps",
            self.total_timesteps <= MAX_TOTAL_TIMESTEPS,
            self.total_timesteps,
            "may be at most MAX_TOTAL_TIMESTEPS = 1,000,000,000",
        )?;
        check(
            "adam_epsilon",
            self.adam_epsilon > 0.0 && self.adam_epsilon.is_finite(),
            self.adam_epsilon,
            "must be positive",
        )?;
        check(
            "action_l2",
            self.action_l2.is_finite() && self.action_l2 >= 0.0,
            self.action_l2,
            "must be non-negative",
        )?;
        check(
            "random_eps",
            (0.0..=1.0).contains(&self.random_eps),
            self.random_eps,
            "must lie in [0, 1]",
        )?;
        if let Some(c) = self.obs_clip {
            check(
                "obs_clip",
                c.is_finite() && c > 0.0,
                c,
                "must be positive (0 disables it)",
            )?;
        }
        check(
            "policy_delay",
            self.policy_delay > 0,
            self.policy_delay,
            "must be at least 1",
        )?;
        check(
            "target_policy_noise",
            self.target_policy_noise.is_finite() && self.target_policy_noise >= 0.0,
            self.target_policy_noise,
            "must be non-negative",
        )?;
        check(
            "target_noise_clip",
            self.target_noise_clip.is_finite() && self.target_noise_clip >= 0.0,
            self.target_noise_clip,
            "must be non-negative",
        )?;
        check(
            "n_critics",
            (1..=10).contains(&self.n_critics),
            self.n_critics,
            "must lie in 1..=10",
        )?;
        check(
            "target_update_interval",
            self.target_update_interval > 0,
            self.target_update_interval,
            "must be at least 1",
        )?;
        match self.ent_coef {
            EntCoef::Auto { init } | EntCoef::Fixed(init) => {
                check(
                    "ent_coef",
                    init.is_finite() && init > 0.0,
                    init,
                    "must be positive",
                )?;
            }
        }
        if let Some(h) = &self.her {
            check(
                "n_sampled_goal",
                h.n_sampled_goal > 0,
                h.n_sampled_goal,
                "must be at least 1",
            )?;
        }
        Ok(())
    }

    /// Whether `other` learns the same way: equal in everything but `total_timesteps` (a run
    /// may be resumed to train longer).
    pub fn same_learning(&self, other: &AlgoConfig) -> bool {
        let mut a = self.clone();
        a.total_timesteps = other.total_timesteps;
        a == *other
    }

    /// A TOML rendering of the resolved configuration (for a run directory).
    ///
    /// # Errors
    /// Only if serialisation fails (a defect).
    pub fn to_toml(&self) -> Result<String, ConfigError> {
        toml::to_string_pretty(self).map_err(|e| ConfigError::Parse {
            table: String::new(),
            message: e.to_string(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use wasm_bindgen_test::wasm_bindgen_test;

    #[wasm_bindgen_test(unsupported = test)]
    fn paper_code_matches_what_the_scripts_ran() {
        let td3 = AlgoConfig::preset("paper-code", Algo::Td3, false).unwrap();
        assert_eq!(
            (td3.gamma, td3.learning_rate, td3.tau, td3.batch_size),
            (0.95, 1e-3, 0.005, 256)
        );
        assert_eq!(
            (td3.policy_delay, td3.n_critics, td3.target_policy_noise),
            (2, 2, 0.2)
        );
        assert_eq!(td3.net_arch, vec![256, 256, 256]);
        let ddpg = AlgoConfig::preset("paper-code", Algo::Ddpg, false).unwrap();
        assert_eq!(
            (ddpg.policy_delay, ddpg.n_critics, ddpg.target_policy_noise),
            (1, 1, 0.0)
        );
        let ddpg_her = AlgoConfig::preset("paper-code", Algo::Ddpg, true).unwrap();
        assert_eq!(
            ddpg_her.n_critics, 2,
            "the paper's DDPG+HER script passes n_critics = 2"
        );
        let her = ddpg_her.her.unwrap();
        assert_eq!(
            (her.n_sampled_goal, her.goal_selection_strategy),
            (4, GoalSelection::Future)
        );
        assert!((her.her_ratio() - 0.8).abs() < 1e-12);
        let sac = AlgoConfig::preset("paper-code", Algo::Sac, false).unwrap();
        assert_eq!(sac.ent_coef, EntCoef::Auto { init: 1.0 });
        assert_eq!(sac.target_entropy, None);
        let a1 = AlgoConfig::preset("paper-table-a1", Algo::Td3, true).unwrap();
        assert_eq!(
            (
                a1.tau,
                a1.action_l2,
                a1.random_eps,
                a1.action_noise_std,
                a1.obs_clip
            ),
            (0.05, 1.0, 0.3, 0.2, Some(1.0))
        );
    }

    #[wasm_bindgen_test(unsupported = test)]
    fn unknown_keys_and_impossible_values_are_named() {
        let mut o = Table::new();
        o.insert("learning_rat".into(), Value::Float(0.1));
        let e = AlgoConfig::resolve(PAPER_CODE, Algo::Td3, false, &o).unwrap_err();
        assert!(e.to_string().contains("learning_rat"), "{e}");
        let mut o = Table::new();
        o.insert("gamma".into(), Value::Float(1.5));
        assert!(matches!(
            AlgoConfig::resolve(PAPER_CODE, Algo::Td3, false, &o),
            Err(ConfigError::Invalid { key: "gamma", .. })
        ));
        let mut o = Table::new();
        o.insert("net_arch".into(), Value::Array(vec![]));
        assert!(matches!(
            AlgoConfig::resolve(PAPER_CODE, Algo::Sac, false, &o),
            Err(ConfigError::Invalid {
                key: "net_arch",
                ..
            })
        ));
        let bad = format!("{PAPER_CODE}\n[sacc]\nx = 1\n");
        assert!(matches!(
            AlgoConfig::resolve(&bad, Algo::Sac, false, &Table::new()),
            Err(ConfigError::Parse { .. })
        ));
        assert!(matches!(
            AlgoConfig::preset("paper", Algo::Td3, false),
            Err(ConfigError::UnknownPreset { .. })
        ));
        assert!(matches!(
            "ppo".parse::<Algo>(),
            Err(ConfigError::UnknownAlgo { .. })
        ));
        let mut o = Table::new();
        o.insert(
            "goal_selection_strategy".into(),
            Value::String("sometimes".into()),
        );
        assert!(AlgoConfig::resolve(PAPER_CODE, Algo::Td3, true, &o).is_err());
    }

    #[wasm_bindgen_test(unsupported = test)]
    fn sizes_past_their_caps_are_refused_before_anything_is_allocated() {
        let refused = |key: &str, value: Value| {
            let mut o = Table::new();
            o.insert(key.into(), value);
            match AlgoConfig::resolve(PAPER_CODE, Algo::Td3, true, &o) {
                Err(ConfigError::Invalid { key: k, reason, .. }) => {
                    assert_eq!(k, key);
                    reason
                }
                other => panic!("{key}: {other:?}"),
            }
        };
        let at_most = |key: &str, cap: i64| {
            let mut o = Table::new();
            o.insert(key.into(), Value::Integer(cap));
            assert!(
                AlgoConfig::resolve(PAPER_CODE, Algo::Td3, true, &o).is_ok(),
                "{key} = {cap} is allowed"
            );
            assert!(refused(key, Value::Integer(cap + 1)).contains("at most"));
        };
        at_most("buffer_size", MAX_BUFFER_SIZE as i64);
        at_most("total_timesteps", MAX_TOTAL_TIMESTEPS as i64);
        let widths = |w: Vec<i64>| Value::Array(w.into_iter().map(Value::Integer).collect());
        let too_wide = vec![MAX_NET_WIDTH as i64 + 1];
        assert!(refused("net_arch", widths(too_wide)).contains("MAX_NET_WIDTH"));
        let too_deep = vec![8; MAX_NET_DEPTH + 1];
        assert!(refused("net_arch", widths(too_deep)).contains("MAX_NET_DEPTH"));
    }

    #[wasm_bindgen_test(unsupported = test)]
    fn a_resolved_config_round_trips_through_toml() {
        let c = AlgoConfig::preset("paper-code", Algo::Sac, true).unwrap();
        let text = c.to_toml().unwrap();
        let back: AlgoConfig = toml::from_str(&text).unwrap();
        assert_eq!(back, c);
    }
}
