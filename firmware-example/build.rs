//! Puts memory.x on the linker path and stages the policy blob and SCADA trace that the
//! firmware embeds. Inputs: $WAKESTEER_POLICY and $WAKESTEER_TRACE, else data/policy.bin and
//! data/trace.bin (written by `make demo`). A file named by the environment that does not
//! exist is a build error naming the path; a missing default file embeds an empty one (so
//! the no-panic check builds without data), and the firmware then exits with code 2 (no
//! policy) or 3 (no trace).
use std::path::{Path, PathBuf};

fn stage(var: &str, default: &str, name: &str, out: &Path) {
    println!("cargo:rerun-if-env-changed={var}");
    let named = std::env::var(var).ok().map(PathBuf::from);
    let src = named.clone().unwrap_or_else(|| PathBuf::from(default));
    println!("cargo:rerun-if-changed={}", src.display());
    let bytes = match (std::fs::read(&src), &named) {
        (Ok(b), _) => b,
        (Err(e), Some(p)) => {
            // Fail the build: a firmware with an empty policy would only say so under QEMU.
            eprintln!("error: {var}={} cannot be read: {e}", p.display());
            std::process::exit(1);
        }
        (Err(_), None) => {
            println!(
                "cargo:warning={} not found: embedding an empty {name}",
                src.display()
            );
            Vec::new()
        }
    };
    std::fs::write(out.join(name), bytes).expect("write OUT_DIR");
}

fn main() {
    let out = PathBuf::from(std::env::var("OUT_DIR").expect("OUT_DIR"));
    std::fs::write(out.join("memory.x"), include_bytes!("memory.x")).expect("write memory.x");
    println!("cargo:rustc-link-search={}", out.display());
    println!("cargo:rerun-if-changed=memory.x");
    stage("WAKESTEER_POLICY", "data/policy.bin", "policy.bin", &out);
    stage("WAKESTEER_TRACE", "data/trace.bin", "trace.bin", &out);
}
