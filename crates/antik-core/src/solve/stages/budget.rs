//! Stage 3c, the time budget (see [`crate::solve::SolveOptions::budget`]): every
//! pose of an iteration is charged its share of the iteration's CPU time (wall time
//! × worker threads ÷ poses in it) and stops once its charge reaches the budget.

use crate::solve::work::Work;
use std::time::Duration;

/// Charges the poses `ws` of one iteration that took `elapsed`, against `budget`.
pub fn charge<'a>(
    ws: impl ExactSizeIterator<Item = &'a mut Work>,
    elapsed: Duration,
    budget: Duration,
) {
    let share =
        elapsed.as_secs_f64() * rayon::current_num_threads() as f64 / ws.len().max(1) as f64;
    for w in ws {
        w.spent += share;
        w.done |= w.spent >= budget.as_secs_f64();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn poses_share_the_iteration_and_stop_at_the_budget() {
        let mut ws = vec![Work::new(); 4];
        let threads = rayon::current_num_threads() as f64;
        let it = Duration::from_millis(4);
        // Each pose's share: 4 ms × threads / 4 poses = threads ms.
        let budget = Duration::from_secs_f64(2.5e-3 * threads);
        charge(ws.iter_mut(), it, budget);
        assert!(
            ws.iter()
                .all(|w| !w.done && (w.spent - 1e-3 * threads).abs() < 1e-12)
        );
        charge(ws.iter_mut(), it, budget);
        assert!(ws.iter().all(|w| !w.done));
        charge(ws.iter_mut(), it, budget);
        assert!(ws.iter().all(|w| w.done));
    }
}
