//! Fuzzes `motus_sim::readers::Reader::Urdf`: any input gives a value or a
//! located error. Run with tools/fuzz (seeded with the repository's real files).

#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = motus_sim::readers::Reader::Urdf.read(data);
});
