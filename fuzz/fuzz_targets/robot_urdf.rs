//! URDF robots on arbitrary text, then FK of what parses at q = 0.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(robot) = antik::Robot::from_urdf_str(text, None, None, "fuzz.urdf") {
        let q = vec![0.0; robot.dof()];
        let _ = robot.fk(&q);
        let _ = antik::Solver::builder(&robot)
            .backend(antik::Backend::Cpu)
            .build();
    }
});
