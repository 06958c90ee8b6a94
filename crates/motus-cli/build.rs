//! Links the `motus` binary with packed relative relocations (DT_RELR) on GNU/Linux, so that
//! the dynamic loader spends less of each short command's start-up time relocating it
//! (GNU ld before 2.38 ignores the option with a warning).

fn main() {
    let os = std::env::var("CARGO_CFG_TARGET_OS").unwrap_or_default();
    let env = std::env::var("CARGO_CFG_TARGET_ENV").unwrap_or_default();
    if os == "linux" && env == "gnu" {
        println!("cargo:rustc-link-arg-bins=-Wl,-z,pack-relative-relocs");
    }
}
