//! Bindings to Debian's libapriltag (3.3.0), generated from the installed headers. Facts that shape
//! them (../shared/reference/perception-opencv-apriltag.md): `apriltag_detector_add_family` and
//! every `zarray_*` are `static inline` (no symbols: call `apriltag_detector_add_family_bits`, read
//! `zarray_t` directly); `matd_*` is not exported (free pose matrices with libc `free`).

fn main() {
    // The wrapper assumes 3.x's conventions: `zarray_t`'s layout read directly, pose matrices
    // (`matd_t`) and detections freed as 3.1–3.4 free them, `quad_im` blurred in place for
    // decimate ≤ 1 (the wrapper copies the image then). Another major version fails the build here.
    let lib = pkg_config::Config::new()
        .range_version("3.1".."4")
        .probe("apriltag")
        .expect(
            "libapriltag 3.x not found by pkg-config: apt-get install libapriltag-dev (scripts/setup.sh)",
        );
    let mut builder = bindgen::Builder::default()
        .header("wrapper.h")
        .allowlist_function("apriltag_detector_.*|apriltag_detections_destroy|tag36h11_.*|estimate_tag_pose")
        .allowlist_type("apriltag_.*|image_u8_t|zarray_t|matd_t")
        .derive_default(true)
        .layout_tests(false)
        .parse_callbacks(Box::new(bindgen::CargoCallbacks::new()));
    for p in &lib.include_paths {
        builder = builder.clang_arg(format!("-I{}", p.display()));
    }
    let out = std::path::PathBuf::from(std::env::var("OUT_DIR").expect("OUT_DIR"));
    builder
        .generate()
        .expect("bindgen over <apriltag/apriltag.h>")
        .write_to_file(out.join("apriltag_bindings.rs"))
        .expect("writing the bindings");
    println!("cargo:rerun-if-changed=wrapper.h");
}
