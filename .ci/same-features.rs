//! mcvar's build script, which builds nothing: it exists so that
//! Cargo.toml's [build-dependencies] can ask for the syn features pyo3's
//! macros ask for, which makes `cargo test` and the Python extension compile
//! the same proc-macros, and so share every artifact (see Cargo.toml and
//! python/Cargo.toml).

fn main() {
    println!("cargo::rerun-if-changed=.ci/same-features.rs");
}
