//! Before any work: every path a run will write, compared with every other
//! and with the scenario file it reads, after resolving each (symlinks
//! followed, `..` removed), so that one output never overwrites another or
//! the input.

use std::path::{Component, Path, PathBuf};

use crate::output::check_output_file;
use crate::output::frames::{check_frames_dir, is_frame_name};
use crate::output::plots::{COMPARISON_FIGURE, PLOTS_FIGURES};
use crate::scenario::ScenarioError;

/// What one flag writes.
#[derive(Debug, Clone)]
pub(super) enum Written {
    /// One file.
    File(PathBuf),
    /// Frames and the manifest in a folder.
    Frames(PathBuf),
    /// Figures (`NAME.png`, `NAME.svg`) in a folder.
    Figures(PathBuf, &'static [&'static str]),
}

/// The file names a [`Written`] folder holds, for a test of membership.
fn folder_writes(written: &Written, name: &str) -> bool {
    match written {
        Written::File(_) => false,
        Written::Frames(_) => is_frame_name(name) || name == "manifest.json",
        Written::Figures(_, figures) => figures.iter().any(|f| {
            name.strip_suffix(".png")
                .or_else(|| name.strip_suffix(".svg"))
                .is_some_and(|stem| stem == *f)
        }),
    }
}

impl Written {
    fn path(&self) -> &Path {
        match self {
            Written::File(p) | Written::Frames(p) | Written::Figures(p, _) => p,
        }
    }
}

/// The figures `--plots` may write.
pub(super) const TIME_SERIES: &[&str] = &PLOTS_FIGURES;
/// The figure `--compare-integrators` writes.
pub(super) const COMPARISON: &[&str] = &[COMPARISON_FIGURE];

/// `path` made absolute and resolved: `.` and `..` applied lexically,
/// then the longest existing ancestor canonicalised (symlinks followed)
/// and the rest appended.
pub(super) fn resolve(path: &Path) -> PathBuf {
    let mut lexical = PathBuf::new();
    let absolute = if path.is_absolute() {
        path.to_path_buf()
    } else {
        std::env::current_dir().unwrap_or_default().join(path)
    };
    for part in absolute.components() {
        match part {
            Component::ParentDir => {
                lexical.pop();
            }
            Component::CurDir => {}
            other => lexical.push(other.as_os_str()),
        }
    }
    let mut existing = lexical.as_path();
    let mut rest = Vec::new();
    // Bounded by the number of components of `path`.
    loop {
        if let Ok(mut canonical) = existing.canonicalize() {
            canonical.extend(rest.iter().rev());
            return canonical;
        }
        match (existing.file_name(), existing.parent()) {
            (Some(name), Some(parent)) => {
                rest.push(name);
                existing = parent;
            }
            _ => return lexical,
        }
    }
}

/// Refuse, now rather than after the run has worked for it, an output
/// file that is an existing folder or lies under a file, and a folder
/// output that is a file or holds a folder named like a frame; the flag
/// is named with the writer's own reason.
pub(super) fn check_places(outputs: &[(&'static str, Written)]) -> Result<(), ScenarioError> {
    for (flag, written) in outputs {
        if let Written::Frames(dir) | Written::Figures(dir, _) = written
            && dir.as_os_str() == "-"
        {
            // `-` is standard output for a file; a folder of files cannot
            // go there, and a folder named `-` is surely not what was meant.
            return Err(ScenarioError::flag(
                flag,
                "`-` (standard output) takes one file, not a folder of them: give a folder (./- for one named `-`)",
            ));
        }
        let checked = match written {
            Written::File(path) => check_output_file(path),
            Written::Frames(dir) | Written::Figures(dir, _) => check_frames_dir(dir),
        };
        checked.map_err(|e| ScenarioError::flag(flag, e.to_string()))?;
    }
    Ok(())
}

/// Refuse, with both flags named, any two outputs that would write the same
/// file, and any output that would overwrite `input` (the scenario file).
pub(super) fn check_clashes(
    outputs: &[(&'static str, Written)],
    input: Option<&Path>,
) -> Result<(), ScenarioError> {
    let resolved: Vec<(&'static str, &Written, PathBuf)> = outputs
        .iter()
        .filter(|(_, w)| w.path() != Path::new("-"))
        .map(|(flag, w)| (*flag, w, resolve(w.path())))
        .collect();
    let clash = |a: &'static str, b: &str, path: &Path, what: &str| {
        ScenarioError::flag(
            a,
            format!(
                "{a} and {b} would both write {}{what}: give them different paths",
                path.display()
            ),
        )
    };
    if let Some(input) = input {
        let input = resolve(input);
        for (flag, written, path) in &resolved {
            let hits = match written {
                Written::File(_) => *path == input,
                _ => {
                    input.parent() == Some(path.as_path())
                        && input
                            .file_name()
                            .and_then(|n| n.to_str())
                            .is_some_and(|n| folder_writes(written, n))
                }
            };
            if hits || *path == input {
                return Err(ScenarioError::flag(
                    flag,
                    format!(
                        "{flag} would overwrite the scenario file {} that the run reads",
                        input.display()
                    ),
                ));
            }
        }
    }
    for (i, (flag_a, written_a, path_a)) in resolved.iter().enumerate() {
        for (flag_b, written_b, path_b) in &resolved[i + 1..] {
            match (written_a, written_b) {
                (Written::File(_), Written::File(_)) if path_a == path_b => {
                    return Err(clash(flag_a, flag_b, path_a, ""));
                }
                (Written::File(_), folder) | (folder, Written::File(_))
                    if !matches!(folder, Written::File(_)) =>
                {
                    let (file_flag, file, dir_flag, dir) = if matches!(written_a, Written::File(_))
                    {
                        (flag_a, path_a, flag_b, path_b)
                    } else {
                        (flag_b, path_b, flag_a, path_a)
                    };
                    let inside = file.parent() == Some(dir.as_path())
                        && file
                            .file_name()
                            .and_then(|n| n.to_str())
                            .is_some_and(|n| folder_writes(folder, n));
                    if file == dir {
                        return Err(clash(
                            file_flag,
                            dir_flag,
                            file,
                            " (one as a file, one as a folder)",
                        ));
                    }
                    if inside {
                        return Err(clash(file_flag, dir_flag, file, ""));
                    }
                }
                (Written::Frames(_), Written::Frames(_)) if path_a == path_b => {
                    return Err(clash(flag_a, flag_b, path_a, ""));
                }
                (Written::Figures(_, a), Written::Figures(_, b))
                    if path_a == path_b && a.iter().any(|f| b.contains(f)) =>
                {
                    return Err(clash(flag_a, flag_b, path_a, ""));
                }
                _ => {}
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_same_file_through_two_spellings_clashes() {
        let dir = tempfile::tempdir().unwrap();
        let a = dir.path().join("same.png");
        let b = dir.path().join("sub/../same.png");
        std::fs::create_dir(dir.path().join("sub")).unwrap();
        let outputs = [("--csv", Written::File(a)), ("--still", Written::File(b))];
        let e = check_clashes(&outputs, None).unwrap_err().to_string();
        assert!(e.contains("--csv and --still"), "{e}");
    }

    #[test]
    fn a_file_named_like_a_frame_in_the_frames_folder_clashes() {
        let dir = tempfile::tempdir().unwrap();
        let outputs = [
            ("--frames", Written::Frames(dir.path().join("fc"))),
            (
                "--csv",
                Written::File(dir.path().join("fc/frame_000003.png")),
            ),
        ];
        assert!(check_clashes(&outputs, None).is_err());
        let fine = [
            ("--frames", Written::Frames(dir.path().join("fc"))),
            ("--csv", Written::File(dir.path().join("fc/run.csv"))),
        ];
        assert!(check_clashes(&fine, None).is_ok());
    }

    #[test]
    fn an_output_over_the_scenario_file_is_refused() {
        let dir = tempfile::tempdir().unwrap();
        let input = dir.path().join("my.toml");
        std::fs::write(&input, "").unwrap();
        let outputs = [("--csv", Written::File(input.clone()))];
        let e = check_clashes(&outputs, Some(&input))
            .unwrap_err()
            .to_string();
        assert!(e.contains("scenario file"), "{e}");
    }
}
