//! Builds the C++ shim over Debian's Bullet and generates bindings for its C header only.
//!
//! Precision: the single-precision build (`pkg-config bullet`) by default; the cargo feature
//! `float64` links `bullet-float64` and compiles the shim with its `BT_USE_DOUBLE_PRECISION`.

use std::path::PathBuf;

const SHIM_HEADER: &str = "csrc/rsa_bullet.h";
/// The multibody layer's C header (includes `SHIM_HEADER`); bindgen reads both.
const MULTIBODY_HEADER: &str = "csrc/rsa_multibody.h";
/// The C++ definition of `rsa_world` shared by the shim's sources (not read by bindgen).
const WORLD_HEADER: &str = "csrc/rsa_world.hpp";
const SHIM_SOURCES: [&str; 2] = ["csrc/rsa_bullet.cpp", "csrc/rsa_multibody.cpp"];

fn main() {
    for file in [SHIM_HEADER, MULTIBODY_HEADER, WORLD_HEADER].into_iter().chain(SHIM_SOURCES) {
        println!("cargo:rerun-if-changed={file}");
    }
    println!("cargo:rerun-if-changed=build.rs");
    let bullet = probe_bullet();
    compile_shim(&bullet);
    emit_link(&bullet);
    generate_bindings(&bullet);
}

/// Finds the Bullet build matching the selected precision with pkg-config.
fn probe_bullet() -> pkg_config::Library {
    let name = if std::env::var_os("CARGO_FEATURE_FLOAT64").is_some() { "bullet-float64" } else { "bullet" };
    match pkg_config::Config::new().atleast_version("3.0").cargo_metadata(false).probe(name) {
        Ok(lib) => lib,
        Err(e) => panic!(
            "rsa-envs-bullet: pkg-config could not find `{name}` (>= 3.0): {e}\n\
             Install Debian's Bullet: `apt-get install libbullet-dev pkg-config` (the package ships \
             both `bullet` and `bullet-float64`), or set PKG_CONFIG_PATH to a directory with {name}.pc."
        ),
    }
}

/// Defines of the Bullet build as `(name, value)` pairs; the shim must use exactly these.
fn defines(bullet: &pkg_config::Library) -> Vec<(String, Option<String>)> {
    let mut d: Vec<_> = bullet.defines.iter().map(|(k, v)| (k.clone(), v.clone())).collect();
    d.sort();
    d
}

/// Compiles the shim's C++ sources into a static library with the Bullet include paths and defines.
fn compile_shim(bullet: &pkg_config::Library) {
    let mut build = cc::Build::new();
    build.cpp(true).std("c++17").files(SHIM_SOURCES).include("csrc").opt_level(3).warnings(true);
    // Bullet's headers as system headers: their unused-parameter warnings are not ours. The
    // compiler's own system directory stays where it is (re-adding it breaks `#include_next`).
    for p in bullet.include_paths.iter().filter(|p| p.as_path() != std::path::Path::new("/usr/include")) {
        build.flag("-isystem").flag(p.display().to_string());
    }
    for (k, v) in defines(bullet) {
        build.define(&k, v.as_deref());
    }
    build.compile("rsa_bullet_shim");
}

/// Links the Bullet libraries after the shim (the shim needs them, so they come later).
fn emit_link(bullet: &pkg_config::Library) {
    for p in &bullet.link_paths {
        println!("cargo:rustc-link-search=native={}", p.display());
    }
    for l in &bullet.libs {
        println!("cargo:rustc-link-lib={l}");
    }
}

/// Generates Rust declarations for the shim's C header (and nothing of Bullet's C++).
fn generate_bindings(bullet: &pkg_config::Library) {
    let mut builder = bindgen::Builder::default()
        .header(SHIM_HEADER)
        .header(MULTIBODY_HEADER)
        .allowlist_function("rsa_.*")
        .allowlist_type("rsa_.*")
        .allowlist_var("RSA_.*")
        .prepend_enum_name(false)
        .layout_tests(true)
        .derive_default(true)
        .parse_callbacks(Box::new(bindgen::CargoCallbacks::new()));
    for (k, v) in defines(bullet) {
        builder = builder.clang_arg(match v {
            Some(v) => format!("-D{k}={v}"),
            None => format!("-D{k}"),
        });
    }
    let bindings = match builder.generate() {
        Ok(b) => b,
        Err(e) => panic!(
            "rsa-envs-bullet: bindgen failed on {SHIM_HEADER} / {MULTIBODY_HEADER}: {e}\n\
             bindgen needs libclang: `apt-get install libclang-dev` (or set LIBCLANG_PATH)."
        ),
    };
    let out = PathBuf::from(std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR")).join("bindings.rs");
    if let Err(e) = bindings.write_to_file(&out) {
        panic!("rsa-envs-bullet: cannot write {}: {e}", out.display());
    }
}
