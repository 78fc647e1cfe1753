//! Pose readers: CSV, JSON lines and `.npy` on arbitrary bytes; the first byte picks
//! the format. Any result is fine; a panic, an abort or a huge allocation is a bug.
#![no_main]

use antik::io::poses::{parse_csv, parse_jsonl, parse_npy};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Some((&which, rest)) = data.split_first() else {
        return;
    };
    let _ = match which % 3 {
        0 => parse_csv(rest, "fuzz.csv"),
        1 => parse_jsonl(rest, "fuzz.jsonl"),
        _ => {
            // Most inputs fail at the magic: start from a valid prefix half the time.
            if which & 0x80 != 0 {
                let mut b = b"\x93NUMPY\x01\x00".to_vec();
                b.extend_from_slice(rest);
                parse_npy(&b, "fuzz.npy")
            } else {
                parse_npy(rest, "fuzz.npy")
            }
        }
    };
});
