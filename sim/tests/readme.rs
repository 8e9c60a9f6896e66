//! README.md's first set-up command, run as written: its arguments after `cargo run --release
//! -p pdac-sim --` are given to the `pdac` binary this test was built with (the same code;
//! `cargo run` would only build it again), with the output folder replaced by a temporary one.
//! It must walk the 25 steps in 3-D and write every file it promises, as non-empty images.

use std::path::PathBuf;
use std::process::Command;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The first command of the first `sh` block of README.md.
fn first_command() -> String {
    let readme = std::fs::read_to_string(root().join("README.md")).expect("README.md");
    let block = readme
        .split("```sh\n")
        .nth(1)
        .expect("an sh block in README.md");
    block.lines().next().expect("a command").trim().to_string()
}

#[test]
fn readme_main_command_walks_in_3d_and_writes_its_figures() {
    let cmd = first_command();
    let prefix = "cargo run --release -p pdac-sim -- ";
    assert!(cmd.starts_with(prefix), "{cmd}");
    let args: Vec<&str> = cmd[prefix.len()..].split_whitespace().collect();
    assert_eq!(&args[..3], ["walk", "--robot", "robots/gorilla2"], "{cmd}");
    let out_at = args.iter().position(|a| *a == "--out").expect("--out DIR");
    let dir = std::env::temp_dir().join(format!("pdac-readme-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let mut args: Vec<String> = args.iter().map(|s| s.to_string()).collect();
    args[out_at + 1] = dir.display().to_string();
    let out = Command::new(env!("CARGO_BIN_EXE_pdac"))
        .args(&args)
        .current_dir(root())
        .output()
        .expect("pdac runs");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{cmd}\n{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        stdout.contains("walked 25 steps without falling"),
        "{stdout}"
    );
    // One row per step with the promised columns.
    let header = stdout
        .lines()
        .find(|l| l.trim_start().starts_with("step"))
        .expect("a header");
    for col in [
        "length_m", "width_m", "T_s_s", "T_l_s", "C_s", "C_l", "eps_mrad", "vel_m/s",
    ] {
        assert!(header.contains(col), "{header}");
    }
    let rows = stdout
        .lines()
        .filter(|l| {
            l.split_whitespace()
                .next()
                .is_some_and(|w| w.parse::<usize>().is_ok())
        })
        .count();
    assert_eq!(rows, 25, "{stdout}");
    for name in ["fig13.png", "fig14.png", "fig7c.png"] {
        let bytes = std::fs::read(dir.join(name)).expect(name);
        assert!(
            bytes.len() > 10_000 && bytes.starts_with(b"\x89PNG\r\n\x1a\n"),
            "{name}"
        );
    }
    for name in ["fig13.svg", "fig14.svg", "fig7c.svg", "walk.svg"] {
        let text = std::fs::read_to_string(dir.join(name)).expect(name);
        assert!(text.len() > 10_000 && text.contains("<svg"), "{name}");
    }
    let anim = std::fs::read_to_string(dir.join("walk.svg")).unwrap();
    assert!(anim.matches("<animate ").count() >= 20, "an animation");
    for name in ["steps.csv", "sagittal.csv", "lateral.csv"] {
        let text = std::fs::read_to_string(dir.join(name)).expect(name);
        assert!(text.lines().count() > 25, "{name}");
    }
    // No temporary files are left behind.
    for e in std::fs::read_dir(&dir).unwrap() {
        let name = e.unwrap().file_name().to_string_lossy().into_owned();
        assert!(!name.starts_with('.'), "{name}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
