//! The committed C header `include/parahaptic.h` is what cbindgen generates from the crate.
//! `PARAHAPTIC_BLESS=1 cargo test -p parahaptic-ffi header` rewrites it.

use std::path::PathBuf;

#[test]
fn committed_header_matches_cbindgen() {
    let crate_dir = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let config = cbindgen::Config::from_file(crate_dir.join("cbindgen.toml")).unwrap();
    let bindings = cbindgen::Builder::new()
        .with_crate(&crate_dir)
        .with_config(config)
        .generate()
        .expect("cbindgen generates the header");
    let mut generated = Vec::new();
    bindings.write(&mut generated);
    let generated = String::from_utf8(generated).unwrap();
    let path = crate_dir.join("../../include/parahaptic.h");
    if std::env::var_os("PARAHAPTIC_BLESS").is_some() {
        std::fs::write(&path, &generated).unwrap();
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        committed == generated,
        "include/parahaptic.h is stale: run PARAHAPTIC_BLESS=1 cargo test -p parahaptic-ffi header"
    );
    for symbol in [
        "ph_servo_create",
        "ph_servo_step",
        "PH_STATUS_OK",
        "PH_FLAG_TORQUE_LIMITED",
        "PhStepOutput",
    ] {
        assert!(
            generated.contains(symbol),
            "{symbol} missing from the header"
        );
    }
}
