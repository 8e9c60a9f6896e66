//! Compiles the walker's spec (and its URDF) into `OUT_DIR/kneeless_walker.rs`; the `Builder`
//! tells cargo to re-run this script when either file changes.

fn main() {
    if let Err(e) = pdac_codegen::build::Builder::new()
        .spec("robot/walker.toml")
        .compile()
    {
        // One line a problem, `path:line:col: message`, as cargo shows build-script errors.
        eprintln!("{e}");
        std::process::exit(1);
    }
}
