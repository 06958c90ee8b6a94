//! Fuzzes the order parser and planner: any input must give a plan or a located error.
//! Run: cargo +nightly fuzz run parse_orders -- -max_total_time=60

#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let text = String::from_utf8_lossy(data);
    let model = motus_core::models::arm5();
    let Some(table) = motus_lang::BodyTable::builtin("arm5") else { return };
    if let Ok(sentence) = motus_lang::parse(&text) {
        let _ = motus_lang::plan(&model, &table, &sentence, &model.default_q(), &text);
    }
});
