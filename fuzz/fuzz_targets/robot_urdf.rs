//! URDF robots on arbitrary text, then FK of what parses at q = 0.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(chain) = antik::robot::parse_urdf(text, None, None, "fuzz.urdf") {
        let q = vec![0.0; chain.dof()];
        let _ = chain.fk(&q);
        let _ = chain.reduce(&[]);
    }
});
