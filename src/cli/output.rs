//! Where a command writes its report: an explicit `--out` is written as asked, but a default
//! folder that already holds files (the committed `reports/paper/`, `reports/<name>/`) is not
//! overwritten without `--force` (issue 16), so that a trial run never dirties the tree.

use std::path::{Path, PathBuf};

use super::Failure;

/// The folder to write: `explicit` (`--out`) as given; else `default`, when it is empty or
/// missing, or when `force` is set. The check runs before any work, so a refused command costs
/// nothing.
pub fn report_dir(
    explicit: Option<&Path>,
    default: PathBuf,
    force: bool,
) -> Result<PathBuf, Failure> {
    if let Some(dir) = explicit {
        return Ok(dir.to_path_buf());
    }
    let holds_files = std::fs::read_dir(&default).is_ok_and(|mut d| d.next().is_some());
    if holds_files && !force {
        return Err(Failure::bad_input(anyhow::anyhow!(
            "{} already holds a report (perhaps the committed one), and the default folder is \
             never overwritten: give --out DIR for another folder, or --out {} or --force to \
             replace it on purpose",
            default.display(),
            default.display()
        )));
    }
    Ok(default)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_default_folder_with_files_needs_out_or_force() {
        let dir = std::env::temp_dir().join(format!("damper-out-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        // Missing or empty: written.
        assert!(report_dir(None, dir.clone(), false).is_ok());
        std::fs::create_dir_all(&dir).unwrap();
        assert!(report_dir(None, dir.clone(), false).is_ok());
        std::fs::write(dir.join("report.md"), "x").unwrap();
        let e = report_dir(None, dir.clone(), false).unwrap_err();
        assert_eq!(e.code, super::super::EXIT_BAD_INPUT);
        assert!(e.error.to_string().contains("--force"));
        assert_eq!(report_dir(None, dir.clone(), true).unwrap(), dir);
        assert_eq!(
            report_dir(Some(&dir), PathBuf::from("x"), false).unwrap(),
            dir
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
