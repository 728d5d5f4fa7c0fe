//! Robots that are not built in: a URDF with a `reach.toml` beside it, or with one derived
//! (`robots::derive`). A run, and a policy exported from it, carry the robot in a `robot/`
//! folder (the URDF and its spec), so that `eval`, `export` and a resumed run rebuild the same
//! environment from the folder alone.

use std::fs;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use robots::RobotPackage;
use robots::derive::{self, DeriveOptions};

/// The folder a run or a policy keeps its custom robot in.
pub const ROBOT_DIR: &str = "robot";

/// A custom robot: its files as text, and the package they load as.
#[derive(Debug, Clone)]
pub struct CustomRobot {
    /// The URDF's file name (as the spec's `urdf` names it).
    pub urdf_name: String,
    /// The URDF text.
    pub urdf: String,
    /// The `reach.toml` text.
    pub spec: String,
    /// The package.
    pub package: RobotPackage,
}

impl CustomRobot {
    /// Writes `dir/robot/<urdf>` and `dir/robot/reach.toml`.
    ///
    /// # Errors
    /// I/O failures.
    pub fn save(&self, dir: &Path) -> Result<()> {
        let folder = dir.join(ROBOT_DIR);
        fs::create_dir_all(&folder).with_context(|| format!("creating {}", folder.display()))?;
        fs::write(folder.join(&self.urdf_name), &self.urdf)
            .with_context(|| format!("writing {}", folder.join(&self.urdf_name).display()))?;
        fs::write(folder.join("reach.toml"), &self.spec)
            .with_context(|| format!("writing {}", folder.join("reach.toml").display()))?;
        Ok(())
    }
}

fn spec_urdf_name(spec: &str, path: &Path) -> Result<String> {
    let table: toml::Table =
        toml::from_str(spec).with_context(|| format!("{} is not TOML", path.display()))?;
    let Some(name) = table.get("urdf").and_then(|v| v.as_str()) else {
        bail!("{} names no `urdf`", path.display());
    };
    let plain = Path::new(name).components().count() == 1 && !name.contains("..");
    if !plain {
        bail!(
            "{}: `urdf` must name a file beside it, not `{name}`",
            path.display()
        );
    }
    Ok(name.to_owned())
}

/// The robot of a URDF file: its `reach.toml` beside it when that spec names this URDF, else a
/// derived one (the report is printed unless `quiet`).
///
/// # Errors
/// An unreadable or bad URDF or spec, a derivation that fails.
pub fn from_urdf(urdf_path: &Path, tip: Option<String>, quiet: bool) -> Result<CustomRobot> {
    let urdf = fs::read_to_string(urdf_path)
        .with_context(|| format!("reading {}", urdf_path.display()))?;
    let urdf_name = urdf_path
        .file_name()
        .map(|f| f.to_string_lossy().into_owned())
        .with_context(|| format!("{} is not a file name", urdf_path.display()))?;
    let beside = urdf_path.with_file_name("reach.toml");
    if beside.is_file() {
        let spec =
            fs::read_to_string(&beside).with_context(|| format!("reading {}", beside.display()))?;
        if spec_urdf_name(&spec, &beside)? == urdf_name {
            let package = RobotPackage::from_strs(&urdf, &spec).with_context(|| {
                format!("loading {} with {}", urdf_path.display(), beside.display())
            })?;
            return Ok(CustomRobot {
                urdf_name,
                urdf,
                spec,
                package,
            });
        }
    }
    let derived = derive::from_urdf_file(
        urdf_path,
        &DeriveOptions {
            tip,
            ..DeriveOptions::default()
        },
    )
    .with_context(|| format!("deriving a reach spec for {}", urdf_path.display()))?;
    if !quiet {
        println!("{}", derived.report);
    }
    Ok(CustomRobot {
        urdf_name,
        urdf,
        spec: derived.toml,
        package: derived.package,
    })
}

/// The custom robot folder of `dir` (`dir/robot/`, else `dir/../robot/` for a run's `model/`,
/// whichever has a `reach.toml`), with its spec's text and the URDF file name the spec gives.
///
/// # Errors
/// A spec that cannot be read or names no plain file beside it.
fn robot_spec(dir: &Path) -> Result<Option<(PathBuf, String, String)>> {
    let Some(folder) = [Some(dir), dir.parent()]
        .into_iter()
        .flatten()
        .map(|d| d.join(ROBOT_DIR))
        .find(|f| f.join("reach.toml").is_file())
    else {
        return Ok(None);
    };
    let spec_path = folder.join("reach.toml");
    let spec = fs::read_to_string(&spec_path)
        .with_context(|| format!("reading {}", spec_path.display()))?;
    let urdf_name = spec_urdf_name(&spec, &spec_path)?;
    Ok(Some((folder, spec, urdf_name)))
}

/// The URDF of the custom robot kept in `dir/robot/` (or `dir/../robot/`), as a command line
/// names it: relative to the repository's root (where `cargo run -p train` runs) when it lies
/// inside, else absolute. `None` for a built-in robot.
///
/// # Errors
/// A spec that cannot be read or names no plain file.
pub fn command_path(dir: &Path) -> Result<Option<String>> {
    let Some((folder, _, urdf_name)) = robot_spec(dir)? else {
        return Ok(None);
    };
    let urdf = folder.join(urdf_name);
    let urdf = urdf.canonicalize().unwrap_or(urdf);
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let shown = match root.canonicalize() {
        Ok(root) => urdf.strip_prefix(&root).unwrap_or(&urdf).to_path_buf(),
        Err(_) => urdf,
    };
    Ok(Some(shown.to_string_lossy().into_owned()))
}

/// The custom robot kept in `dir/robot/` (or in `dir/../robot/`, for a run's `model/`), if any.
///
/// # Errors
/// A folder whose files do not load.
pub fn from_dir(dir: &Path) -> Result<Option<CustomRobot>> {
    let Some((folder, spec, urdf_name)) = robot_spec(dir)? else {
        return Ok(None);
    };
    let urdf_path = folder.join(&urdf_name);
    let urdf = fs::read_to_string(&urdf_path)
        .with_context(|| format!("reading {}", urdf_path.display()))?;
    let package = RobotPackage::from_strs(&urdf, &spec)
        .with_context(|| format!("loading the robot in {}", folder.display()))?;
    Ok(Some(CustomRobot {
        urdf_name,
        urdf,
        spec,
        package,
    }))
}
