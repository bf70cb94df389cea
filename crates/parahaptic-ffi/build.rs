//! Gives `libparahaptic.so` the soname `libparahaptic.so.<PH_ABI_VERSION>` on Linux, so a
//! program linked against one C ABI version refuses to load a library of another (the loader
//! looks for the file of its soname; `make install` puts it beside the `libparahaptic.so` link).
//! The version is read from `src/lib.rs`, where `PH_ABI_VERSION` is defined once.

use std::fs;

fn main() {
    println!("cargo:rerun-if-changed=src/lib.rs");
    println!("cargo:rerun-if-changed=build.rs");
    if std::env::var("CARGO_CFG_TARGET_OS").as_deref() != Ok("linux") {
        return;
    }
    let src = fs::read_to_string("src/lib.rs").expect("src/lib.rs is readable");
    let abi = src
        .lines()
        .find_map(|l| l.trim().strip_prefix("pub const PH_ABI_VERSION: u32 = "))
        .and_then(|rest| rest.trim_end_matches(';').trim().parse::<u32>().ok())
        .expect("src/lib.rs defines `pub const PH_ABI_VERSION: u32 = N;`");
    println!("cargo:rustc-cdylib-link-arg=-Wl,-soname,libparahaptic.so.{abi}");
}
