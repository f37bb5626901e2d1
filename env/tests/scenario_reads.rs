//! Scenario files are read by one bounded reader: regular files only, at most
//! `MAX_SCENARIO_BYTES`.

use colav_env::scenario::spec::MAX_SCENARIO_BYTES;
use colav_env::scenario::ScenarioSpec;

use crate::common::example::EXAMPLE;

/// A fresh folder under the system temp folder for this test.
fn scratch(name: &str) -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("colav-hardening-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[cfg(unix)]
#[test]
fn a_character_device_is_refused_by_name_without_reading() {
    // Before: read_to_string("/dev/zero") grew without bound.
    let e = ScenarioSpec::from_file("/dev/zero")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("/dev/zero") && e.contains("not a regular file") && e.contains("character"),
        "{e}"
    );
}

#[cfg(unix)]
#[test]
fn a_named_pipe_is_refused_by_name_without_opening() {
    let d = scratch("fifo");
    let fifo = d.join("pipe.toml");
    let ok = std::process::Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap();
    assert!(ok.success());
    // A writer so that the unfixed reader does not block forever but reads a scenario;
    // the fixed one never opens the pipe (the writer thread stays blocked and is left).
    let w = fifo.clone();
    std::thread::spawn(move || {
        use std::io::Write;
        if let Ok(mut f) = std::fs::OpenOptions::new().write(true).open(&w) {
            let _ = f.write_all(EXAMPLE.as_bytes());
        }
    });
    let e = ScenarioSpec::from_file(&fifo).unwrap_err().to_string();
    assert!(
        e.contains("pipe.toml") && e.contains("not a regular file") && e.contains("named pipe"),
        "{e}"
    );
    // load_dir reads through the same reader.
    let e = ScenarioSpec::load_dir(&d).unwrap_err().to_string();
    assert!(e.contains("named pipe"), "{e}");
}

#[test]
fn a_folder_named_like_a_scenario_is_refused_by_load_dir() {
    let d = scratch("dir");
    std::fs::write(d.join("a.toml"), EXAMPLE).unwrap();
    std::fs::create_dir(d.join("b.toml")).unwrap();
    let e = ScenarioSpec::load_dir(&d).unwrap_err().to_string();
    assert!(
        e.contains("b.toml") && e.contains("not a regular file"),
        "{e}"
    );
}

#[test]
fn a_file_over_the_size_limit_is_refused_naming_the_limit() {
    let d = scratch("big");
    let big = d.join("big.toml");
    // A valid scenario padded with a comment past the limit.
    let mut text = EXAMPLE.to_owned();
    text.push('#');
    text.push_str(&"x".repeat(MAX_SCENARIO_BYTES as usize));
    text.push('\n');
    std::fs::write(&big, &text).unwrap();
    let e = ScenarioSpec::from_file(&big).unwrap_err().to_string();
    assert!(
        e.contains("big.toml") && e.contains(&MAX_SCENARIO_BYTES.to_string()),
        "{e}"
    );
    let e = ScenarioSpec::load_dir(&d).unwrap_err().to_string();
    assert!(e.contains(&MAX_SCENARIO_BYTES.to_string()), "{e}");
    // At the limit it is read.
    let small = d.join("small.toml");
    std::fs::write(&small, EXAMPLE).unwrap();
    ScenarioSpec::from_file(&small).unwrap();
}
