//! Policies dropped onto the page: which of the dropped files is the `policy.json` and which the
//! weights, checked against the caps ([`MAX_DROPPED_FILES`],
//! [`MAX_POLICY_FILE_BYTES`](crate::catalog::MAX_POLICY_FILE_BYTES)) from their names and sizes
//! alone, before any file is read. The page then loads them with
//! [`Planner::from_bytes`](crate::Planner::from_bytes) and hands the policy to the playground,
//! which refuses one trained for another robot or environment.

pub mod robot;

use crate::catalog::MAX_POLICY_FILE_BYTES;

/// The most files one drop may hold: a policy is its `policy.json` and its weights.
pub const MAX_DROPPED_FILES: usize = 2;

/// A dropped file as the browser describes it, before it is read.
#[derive(Clone, Debug, PartialEq)]
pub struct DroppedFile {
    /// The file's name (no folder).
    pub name: String,
    /// Its size in bytes.
    pub bytes: u64,
}

/// Why a drop was refused. Nothing was read.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[non_exhaustive]
pub enum DropError {
    /// Not the two files of a policy.
    #[error(
        "drop a policy's two files together, its policy.json and its weights (as `train export` writes them); got {count} file{}",
        if *count == 1 { "" } else { "s" }
    )]
    Count {
        /// Files dropped.
        count: usize,
    },
    /// A file over [`MAX_POLICY_FILE_BYTES`].
    #[error("`{name}` is {bytes} bytes; a policy file may be at most {max} bytes ({} MiB)", max >> 20)]
    TooLarge {
        /// The file.
        name: String,
        /// Its size.
        bytes: u64,
        /// [`MAX_POLICY_FILE_BYTES`].
        max: u64,
    },
    /// An empty file.
    #[error("`{name}` is empty")]
    Empty {
        /// The file.
        name: String,
    },
    /// No file, or both, named `*.json`.
    #[error(
        "one of the two files must be the policy.json (a name ending in .json) and the other its weights; got {names}"
    )]
    WhichIsWhich {
        /// The names dropped.
        names: String,
    },
    /// A zip with a `policy.json` that cannot be read as a policy's zip.
    #[error("`{name}`: {reason}")]
    PolicyZip {
        /// The zip.
        name: String,
        /// What is wrong.
        reason: String,
    },
}

/// A policy's zip (what the Train panel downloads): `policy.json` and the weights it names at
/// the zip's top level. `Ok(None)` for a zip that is not one (no `policy.json` at its top, or a
/// URDF in it: a robot's files, which go to [`robot`]).
///
/// # Errors
/// [`DropError::PolicyZip`] for a zip that cannot be read, a `policy.json` that is not one, a
/// missing weights file; [`DropError::TooLarge`] for a file over [`MAX_POLICY_FILE_BYTES`].
pub fn policy_zip(name: &str, bytes: &[u8]) -> Result<Option<(String, Vec<u8>)>, DropError> {
    use std::io::Read as _;
    let bad = |reason: String| DropError::PolicyZip {
        name: name.to_owned(),
        reason,
    };
    let mut zip = zip::ZipArchive::new(std::io::Cursor::new(bytes))
        .map_err(|e| bad(format!("not a zip archive ({e})")))?;
    let names: Vec<String> = zip
        .file_names()
        .filter_map(|n| n.ok().map(std::borrow::Cow::into_owned))
        .collect();
    if !names.iter().any(|n| n == "policy.json")
        || names
            .iter()
            .any(|n| n.to_ascii_lowercase().ends_with(".urdf"))
    {
        return Ok(None);
    }
    let mut read = |entry: &str| -> Result<Vec<u8>, DropError> {
        let file = zip
            .by_name(entry)
            .map_err(|e| bad(format!("no `{entry}` in it ({e})")))?;
        if file.size() > MAX_POLICY_FILE_BYTES {
            return Err(DropError::TooLarge {
                name: entry.to_owned(),
                bytes: file.size(),
                max: MAX_POLICY_FILE_BYTES,
            });
        }
        let mut out = Vec::new();
        file.take(MAX_POLICY_FILE_BYTES + 1)
            .read_to_end(&mut out)
            .map_err(|e| bad(format!("`{entry}` could not be read ({e})")))?;
        Ok(out)
    };
    let json = String::from_utf8(read("policy.json")?)
        .map_err(|_| bad("`policy.json` is not UTF-8".into()))?;
    let meta: policy::PolicyMeta =
        serde_json::from_str(&json).map_err(|e| bad(format!("policy.json: {e}")))?;
    let weights = read(&meta.weights)?;
    Ok(Some((json, weights)))
}

/// The indices of the `policy.json` and of the weights among `files`.
///
/// # Errors
/// [`DropError`]: more files than [`MAX_DROPPED_FILES`], a file over
/// [`MAX_POLICY_FILE_BYTES`] or empty, fewer than two files, not exactly one `*.json`.
pub fn pick(files: &[DroppedFile]) -> Result<(usize, usize), DropError> {
    if files.len() > MAX_DROPPED_FILES {
        return Err(DropError::Count { count: files.len() });
    }
    for file in files {
        if file.bytes > MAX_POLICY_FILE_BYTES {
            return Err(DropError::TooLarge {
                name: file.name.clone(),
                bytes: file.bytes,
                max: MAX_POLICY_FILE_BYTES,
            });
        }
        if file.bytes == 0 {
            return Err(DropError::Empty {
                name: file.name.clone(),
            });
        }
    }
    if files.len() < MAX_DROPPED_FILES {
        return Err(DropError::Count { count: files.len() });
    }
    let is_json = |f: &DroppedFile| f.name.to_ascii_lowercase().ends_with(".json");
    match (is_json(&files[0]), is_json(&files[1])) {
        (true, false) => Ok((0, 1)),
        (false, true) => Ok((1, 0)),
        _ => Err(DropError::WhichIsWhich {
            names: files
                .iter()
                .map(|f| format!("`{}`", f.name))
                .collect::<Vec<_>>()
                .join(" and "),
        }),
    }
}

/// The name a dropped policy goes by (`state().policy`, the panel).
pub fn dropped_id(json: &str, weights: &str) -> String {
    format!("dropped: {json} + {weights}")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn file(name: &str, bytes: u64) -> DroppedFile {
        DroppedFile {
            name: name.to_owned(),
            bytes,
        }
    }

    fn zip_of(entries: &[(&str, &[u8])]) -> Vec<u8> {
        use std::io::Write as _;
        let mut zip = zip::ZipWriter::new(std::io::Cursor::new(Vec::new()));
        for (name, bytes) in entries {
            zip.start_file(*name, zip::write::SimpleFileOptions::default())
                .unwrap();
            zip.write_all(bytes).unwrap();
        }
        zip.finish().unwrap().into_inner()
    }

    #[test]
    fn a_policy_zip_gives_its_two_files_and_a_robot_zip_is_left_to_the_robot_drop() {
        let json = include_str!("../../../pretrained/ur3/e1/td3/policy.json");
        let weights: &[u8] = include_bytes!("../../../pretrained/ur3/e1/td3/actor.bpk");
        let zip = zip_of(&[("policy.json", json.as_bytes()), ("actor.bpk", weights)]);
        let (j, w) = policy_zip("p.zip", &zip).unwrap().unwrap();
        assert_eq!((j.as_str(), w.as_slice()), (json, weights));
        // A robot's zip (a URDF in it) or a zip without a policy.json at its top: not a policy's.
        let robot = zip_of(&[
            ("policy.json", json.as_bytes()),
            ("arm/arm.urdf", b"<robot/>"),
        ]);
        assert_eq!(policy_zip("r.zip", &robot), Ok(None));
        assert_eq!(
            policy_zip("o.zip", &zip_of(&[("a/policy.json", b"{}")])),
            Ok(None)
        );
        // A policy's zip that is broken says what is missing.
        let e = policy_zip("p.zip", &zip_of(&[("policy.json", json.as_bytes())])).unwrap_err();
        assert!(e.to_string().contains("no `actor.bpk`"), "{e}");
        let e = policy_zip("p.zip", &zip_of(&[("policy.json", b"{")])).unwrap_err();
        assert!(e.to_string().starts_with("`p.zip`: policy.json:"), "{e}");
        assert!(policy_zip("x.zip", b"not a zip").is_err());
    }

    #[test]
    fn a_policy_json_and_its_weights_are_told_apart_in_either_order() {
        let json = file("policy.json", 3_000);
        let weights = file("actor.bpk", 546_640);
        assert_eq!(pick(&[json.clone(), weights.clone()]), Ok((0, 1)));
        assert_eq!(pick(&[weights, file("POLICY.JSON", 10)]), Ok((1, 0)));
    }

    #[test]
    fn drops_over_the_caps_or_not_a_policy_are_refused() {
        let json = file("policy.json", 3_000);
        let huge = file("actor.bpk", MAX_POLICY_FILE_BYTES + 1);
        let error = pick(&[json.clone(), huge]).unwrap_err();
        assert!(matches!(error, DropError::TooLarge { .. }));
        assert!(
            error
                .to_string()
                .contains("at most 16777216 bytes (16 MiB)"),
            "{error}"
        );
        // One huge file: the size is what is wrong with it, said first.
        assert!(matches!(
            pick(&[file("x.bin", u64::MAX)]),
            Err(DropError::TooLarge { .. })
        ));
        let at_cap = file("actor.bpk", MAX_POLICY_FILE_BYTES);
        assert_eq!(pick(&[json.clone(), at_cap]), Ok((0, 1)));
        assert_eq!(
            pick(std::slice::from_ref(&json)).unwrap_err().to_string(),
            "drop a policy's two files together, its policy.json and its weights (as `train export` writes them); got 1 file"
        );
        assert!(matches!(pick(&[]), Err(DropError::Count { count: 0 })));
        let three = [json.clone(), file("a.bpk", 1), file("b.bpk", 1)];
        assert!(matches!(pick(&three), Err(DropError::Count { count: 3 })));
        assert!(matches!(
            pick(&[json.clone(), file("empty.bpk", 0)]),
            Err(DropError::Empty { .. })
        ));
        let error = pick(&[json.clone(), file("other.json", 5)]).unwrap_err();
        assert!(
            error.to_string().contains("`policy.json` and `other.json`"),
            "{error}"
        );
        assert!(matches!(
            pick(&[file("a.bpk", 5), file("b.bpk", 5)]),
            Err(DropError::WhichIsWhich { .. })
        ));
        assert_eq!(
            dropped_id("policy.json", "actor.bpk"),
            "dropped: policy.json + actor.bpk"
        );
    }
}
