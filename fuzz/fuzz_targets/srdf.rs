//! MoveIt SRDF files on arbitrary text: pairs or an error, never a panic.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let _ = antik_core::collision::srdf::disabled_pairs(text, "fuzz.srdf");
    }
});
