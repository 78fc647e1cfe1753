//! The mesh readers (STL, COLLADA, OBJ) on arbitrary bytes under each kind's name,
//! then the checks and the fit a URDF's mesh goes through.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;

fuzz_target!(|data: &[u8]| {
    for name in ["m.stl", "m.dae", "m.obj", "m"] {
        if let Ok(m) = antik_core::collision::mesh::parse(data, Path::new(name)) {
            assert!(m.vertices.iter().flatten().all(|x| x.is_finite()));
            assert!(m.triangles.iter().flatten().all(|&i| (i as usize) < m.vertices.len()));
            let _ = m.is_closed();
            let _ = m.capped();
        }
    }
});
