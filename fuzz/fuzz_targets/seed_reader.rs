//! Seed files on arbitrary bytes (CSV, `.npy` or JSON lines, the first byte picks), read to
//! the end for a 6-joint robot. Any result is fine; a panic, an abort or a huge
//! allocation is a bug.
#![no_main]

use antik::io::seeds::{SeedFormat, SeedReader};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Some((&which, rest)) = data.split_first() else {
        return;
    };
    let format = [SeedFormat::Csv, SeedFormat::Npy, SeedFormat::Jsonl][(which % 3) as usize];
    let npy = format == SeedFormat::Npy;
    let mut bytes = rest.to_vec();
    if npy && which & 0x80 != 0 {
        // Most inputs fail at the magic: start from a valid prefix half the time.
        let mut b = b"\x93NUMPY\x01\x00".to_vec();
        b.extend_from_slice(rest);
        bytes = b;
    }
    let len = bytes.len() as u64;
    let src = Box::new(std::io::Cursor::new(bytes));
    if let Ok(mut r) = SeedReader::from_reader(src, format, Some(len), "fuzz.seeds", 6) {
        for _ in 0..10_000 {
            match r.next_row() {
                Ok(Some(_)) => {}
                _ => break,
            }
        }
    }
});
