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
