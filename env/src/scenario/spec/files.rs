//! The one bounded reader of scenario files and the lister of a scenario folder: what a
//! file may be (a regular UTF-8 file of at most [`MAX_SCENARIO_BYTES`]) is checked here.

use std::path::Path;

use crate::error::{ConfigError, Result};

/// Largest scenario file [`read_scenario_text`] reads: 1 MiB, far above any hand-written
/// scenario (the largest shipped one is a few KiB).
pub const MAX_SCENARIO_BYTES: u64 = 1 << 20;

/// The scenario files (`*.toml`) of the folder `dir`, in file-name order (the readers'
/// `load_dir`s parse them).
pub fn scenario_files(dir: &Path) -> Result<Vec<std::path::PathBuf>> {
    let mut files: Vec<std::path::PathBuf> = std::fs::read_dir(dir)
        .map_err(|e| ConfigError::Invalid {
            field: dir.display().to_string(),
            message: e.to_string(),
            expected: "a folder of scenario files (*.toml)".into(),
        })?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    Ok(files)
}

/// The one reader of scenario files: the text of `path`, which must be a regular file
/// (checked on its metadata before it is opened, so a FIFO, a character device such as
/// `/dev/zero` or a folder is refused without blocking) of at most
/// [`MAX_SCENARIO_BYTES`] bytes of UTF-8 (at most that many are read, so a file that
/// grows while being read cannot exhaust memory either). Errors name the path.
pub fn read_scenario_text(path: &Path) -> Result<String> {
    use std::io::Read;
    let origin = || path.display().to_string();
    let io_err = |e: std::io::Error| ConfigError::Invalid {
        field: origin(),
        message: e.to_string(),
        expected: "a readable TOML scenario file".into(),
    };
    let meta = std::fs::metadata(path).map_err(io_err)?;
    if !meta.is_file() {
        return Err(ConfigError::Invalid {
            field: origin(),
            message: format!("is not a regular file ({})", file_kind(&meta.file_type())),
            expected: "a regular TOML scenario file".into(),
        });
    }
    let file = std::fs::File::open(path).map_err(io_err)?;
    let mut bytes = Vec::new();
    file.take(MAX_SCENARIO_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(io_err)?;
    if bytes.len() as u64 > MAX_SCENARIO_BYTES {
        return Err(ConfigError::Invalid {
            field: origin(),
            message: format!(
                "is larger than the scenario file limit of {MAX_SCENARIO_BYTES} bytes"
            ),
            expected: format!("a scenario file of at most {MAX_SCENARIO_BYTES} bytes (1 MiB)"),
        });
    }
    String::from_utf8(bytes).map_err(|e| ConfigError::Invalid {
        field: origin(),
        message: format!("is not UTF-8 text ({e})"),
        expected: "a UTF-8 TOML scenario file".into(),
    })
}

/// A file type in words, for the error of [`read_scenario_text`].
fn file_kind(t: &std::fs::FileType) -> &'static str {
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if t.is_fifo() {
            return "a named pipe";
        }
        if t.is_char_device() {
            return "a character device";
        }
        if t.is_block_device() {
            return "a block device";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    if t.is_dir() {
        "a folder"
    } else if t.is_symlink() {
        "a symbolic link"
    } else {
        "not a file"
    }
}
