//! `antik reach --resume`'s checkpoint lines on arbitrary bytes, restored into a
//! small UR5 map that keeps its solutions (the first byte picks whether lines of
//! the real map lead the input): refused or restored, never a panic; what is
//! restored is a prefix of whole lines, and restores again to the same map.
#![no_main]

use antik::reach::{ReachMap, ReachOptions, reach_map_from};
use antik::{Backend, Robot, Solver};
use libfuzzer_sys::fuzz_target;
use std::sync::OnceLock;

struct Fixture {
    solver: Solver,
    opts: ReachOptions,
    lines: Vec<String>,
}

fn fixture() -> &'static Fixture {
    static F: OnceLock<Fixture> = OnceLock::new();
    F.get_or_init(|| {
        let robot = Robot::builtin("ur5").unwrap();
        let solver = Solver::builder(&robot)
            .backend(Backend::Cpu)
            .max_iter(2)
            .build()
            .unwrap();
        let opts = ReachOptions {
            resolution: 0.5,
            orientations: 3,
            keep_solutions: true,
            block: 1,
            ..ReachOptions::default()
        };
        // The lines a run writes, one after each segment.
        let mut lines = Vec::new();
        reach_map_from(
            &solver,
            &opts,
            ReachMap::empty(&solver, &opts).unwrap(),
            0,
            &mut |m, voxels| {
                lines.push(m.segment_line(lines.len(), voxels) + "\n");
                Ok(())
            },
            &mut |_, _| true,
        )
        .unwrap();
        Fixture { solver, opts, lines }
    })
}

fuzz_target!(|data: &[u8]| {
    let Some((&which, rest)) = data.split_first() else {
        return;
    };
    let f = fixture();
    let lead = (which as usize) % (f.lines.len() + 1);
    let mut text: String = f.lines[..lead].concat();
    text.push_str(&String::from_utf8_lossy(rest));
    if let Ok((map, done, bytes)) = ReachMap::restore(&f.solver, &f.opts, "fuzz.partial", &text) {
        assert!(bytes <= text.len() && text.is_char_boundary(bytes));
        assert!(bytes == 0 || text.as_bytes()[bytes - 1] == b'\n');
        let (again, d2, b2) = ReachMap::restore(&f.solver, &f.opts, "fuzz.partial", &text[..bytes])
            .expect("a restored prefix restores again");
        assert_eq!((d2, b2), (done, bytes));
        assert_eq!(again.reached, map.reached);
    }
});
