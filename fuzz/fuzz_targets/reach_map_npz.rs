//! A forward map read back from `.npz` (`antik place --map`): arbitrary bytes, and
//! half the time a valid 2-voxel map's archive with bytes of it overwritten. Any
//! result is fine; a panic, an abort or a huge allocation is a bug. A map read
//! back is then inverted (`antik invert`).
#![no_main]

use antik::io::npz::{Array, NpzWriter};
use antik::reach::ReachMap;
use libfuzzer_sys::fuzz_target;

/// A small valid map's archive.
fn valid() -> Vec<u8> {
    let mut w = NpzWriter::new(std::io::Cursor::new(Vec::new()));
    let centers = [0.05, 0.05, 0.05, 0.15, 0.05, 0.05];
    w.add("centers", &[2, 3], Array::F64(&centers)).unwrap();
    w.add("orientations", &[1, 4], Array::F64(&[1.0, 0.0, 0.0, 0.0])).unwrap();
    w.add("reached", &[2, 1], Array::Bool(&[true, false])).unwrap();
    w.add("rejected", &[2, 1], Array::Bool(&[false, false])).unwrap();
    w.add("index", &[2], Array::F64(&[1.0, 0.0])).unwrap();
    w.add("manipulability", &[2], Array::F64(&[0.1, 0.0])).unwrap();
    w.add("shape", &[3], Array::I64(&[2, 1, 1])).unwrap();
    w.add("bounds", &[6], Array::F64(&[0.0, 0.2, 0.0, 0.1, 0.0, 0.1])).unwrap();
    w.add("resolution", &[], Array::F64(&[0.1])).unwrap();
    w.add("meta", &[], Array::Text("{\"robot\":\"x\",\"dof\":2}")).unwrap();
    w.finish().unwrap().into_inner()
}

fuzz_target!(|data: &[u8]| {
    let Some((&which, rest)) = data.split_first() else {
        return;
    };
    let bytes = if which & 1 == 1 {
        let mut b = valid();
        for pair in rest.chunks(3) {
            if let [hi, lo, v] = *pair {
                let at = (usize::from(hi) << 8 | usize::from(lo)) % b.len();
                b[at] = v;
            }
        }
        b
    } else {
        rest.to_vec()
    };
    if let Ok(arrays) = antik::io::npz::read_npz(&bytes, "fuzz.npz")
        && let Ok((map, _)) = ReachMap::from_arrays(arrays, "fuzz.npz")
    {
        let _ = map.inverse();
    }
});
