//! The committed C header is what cbindgen generates from the sources (no drift):
//! `ANTIK_BLESS=1 cargo test -p antik-ffi --test header` writes it anew.

#[test]
fn the_committed_header_is_what_cbindgen_generates() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let config = cbindgen::Config::from_file(dir.join("cbindgen.toml")).unwrap();
    let mut generated = Vec::new();
    cbindgen::Builder::new()
        .with_crate(dir)
        .with_config(config)
        .generate()
        .expect("cbindgen reads the crate")
        .write(&mut generated);
    let path = dir.join("include/antik.h");
    if std::env::var("ANTIK_BLESS").is_ok_and(|v| v == "1") {
        std::fs::write(&path, &generated).unwrap();
    }
    let committed = std::fs::read(&path).unwrap_or_default();
    assert!(
        committed == generated,
        "include/antik.h differs from what cbindgen generates: run ANTIK_BLESS=1 cargo test -p antik-ffi --test header"
    );
    let text = String::from_utf8(generated).unwrap();
    for name in [
        "antik_solve",
        "antik_position_ik",
        "antik_search_ik",
        "antik_last_error",
        "ANTIK_CODE_TIMEOUT",
    ] {
        assert!(text.contains(name), "{name} missing from the header");
    }
}
