//! The colony: encodings, the fuzzy controller, the pheromone updates, parameters,
//! determinism, and what the presets reach on the paper's problem.

use antik_cli::experiment::run_paper;
use antik_core::colony::pheromone::UpdateRule;
use antik_core::colony::{ColonyParams, FuzzyParams, FuzzyQ, PheromoneModel};
use antik_core::kernel::CpuBackend;
use antik_core::kernel::encoding::{Codec, EncodingKind};
use proptest::prelude::*;

proptest! {
    #[test]
    fn paper_encoding_round_trips_within_one_step(t in -1.0f64..=1.0, d in 2usize..=7) {
        let c = Codec::new(EncodingKind::Paper, d, vec![[-10.0, 10.0]]).unwrap();
        // The grid spans ±(10 − step): D0.D1… with d − 1 magnitude digits.
        let x = t * (10.0 - c.step(0));
        let back = c.decode(&c.encode(&[x]))[0];
        prop_assert!((back - x).abs() <= c.step(0) * 0.5 + 1e-12, "{} -> {}", x, back);
    }

    #[test]
    fn range_encodings_round_trip_within_one_step(t in 0.0f64..=1.0, lo in -4.0f64..0.0, w in 0.01f64..8.0, d in 2usize..=7, gray in any::<bool>()) {
        let kind = if gray { EncodingKind::Gray } else { EncodingKind::Range };
        let c = Codec::new(kind, d, vec![[lo, lo + w]]).unwrap();
        let x = lo + t * w;
        let back = c.decode(&c.encode(&[x]))[0];
        prop_assert!((back - x).abs() <= c.step(0) * 0.5 + 1e-9);
    }

    #[test]
    fn every_path_decodes_inside_the_grid(digits in proptest::collection::vec(0u8..10, 18), kind in 0usize..3) {
        let kind = [EncodingKind::Paper, EncodingKind::Range, EncodingKind::Gray][kind];
        let limits = vec![[-1.0, 2.0], [0.0, 3.0], [-3.0, -1.0]];
        let c = Codec::new(kind, 6, limits.clone()).unwrap();
        let x = c.decode(&digits);
        for (k, v) in x.iter().enumerate() {
            prop_assert!(v.is_finite());
            match kind {
                EncodingKind::Paper => prop_assert!(v.abs() <= 9.9999 + 1e-12),
                _ => prop_assert!(*v >= limits[k][0] && *v <= limits[k][1]),
            }
        }
        // Re-encoding a decoded path gives the same path.
        let again = c.encode(&x);
        let canon = |d: &[u8]| c.decode(d);
        prop_assert_eq!(canon(&again), x);
    }

    #[test]
    fn relative_encoding_round_trips(a in 0.0f64..1.0, b in -1.0f64..0.0, c3 in -0.5f64..0.5) {
        let limits = vec![[0.0, 1.0], [-1.0, 0.0], [-0.5, 0.5]];
        let c = Codec::new(EncodingKind::Range, 6, limits).unwrap().with_relative(&[0.0, 1.0, -1.0]);
        let x = [a, b, c3];
        let back = c.decode(&c.encode(&x));
        for k in 0..3 {
            prop_assert!((back[k] - x[k]).abs() <= 2.0 * c.step(k) + 1e-9, "{:?} -> {:?}", x, back);
        }
    }
}

#[test]
fn fuzzy_q_follows_table1() {
    let f = FuzzyQ::new(FuzzyParams::default(), 1000, 5.0).unwrap();
    // Q is in [0, 1] everywhere.
    for nc in [0.0, 250.0, 500.0, 750.0, 1000.0] {
        for fv in [0.0, 1.0, 2.5, 4.0, 5.0] {
            let q = f.q(nc, fv);
            assert!((0.0..=1.0).contains(&q), "Q({nc}, {fv}) = {q}");
        }
    }
    // Small or middle F: only the Q-small rules fire, whatever NC is.
    let small = f.q(500.0, 0.0);
    assert!(small < 0.3, "{small}");
    assert!((f.q(0.0, 0.0) - f.q(1000.0, 0.0)).abs() < 0.02);
    // Big F: Q-middle early, Q-big late, so Q grows with NC.
    let (early, mid, late) = (f.q(0.0, 5.0), f.q(500.0, 5.0), f.q(1000.0, 5.0));
    assert!(
        early > small + 0.1 && late > early + 0.1 && mid >= early - 1e-9,
        "{early} {mid} {late}"
    );
    assert!(late > 0.6, "{late}");
    // Grows with F at the end of the run.
    assert!(f.q(1000.0, 5.0) > f.q(1000.0, 2.5) && f.q(1000.0, 2.5) >= f.q(1000.0, 0.0) - 1e-9);
    // The activations are Table 1: at (NC big, F big) only Q-big is fully active.
    let act = f.activations(1000.0, 5.0);
    assert!((act[2] - 1.0).abs() < 1e-12 && act[1] < 1.0);
}

#[test]
fn fuzzy_params_are_checked() {
    for p in [
        FuzzyParams {
            nc_sigma: 0.0,
            ..Default::default()
        },
        FuzzyParams {
            f_sigma: f64::NAN,
            ..Default::default()
        },
        FuzzyParams {
            q_sigma: -1.0,
            ..Default::default()
        },
        FuzzyParams {
            resolution: 2,
            ..Default::default()
        },
    ] {
        assert!(FuzzyQ::new(p, 1000, 5.0).is_err());
    }
}

#[test]
fn local_update_k_times_has_the_closed_form() {
    let (rho, tau, tau0) = (0.8f32, 0.01f32, 0.37f32);
    let rule = UpdateRule {
        model: PheromoneModel::Edges,
        columns: 2,
        local_keep: 1.0 - rho,
        local_add: rho * tau,
        global_keep: 0.2,
        evaporate_rows: false,
        bounds: None,
    };
    let mut table = vec![tau0; 200];
    let path = [0x35u32]; // digits 5, 3
    for k in 1..=5 {
        rule.local_update(&mut table, &path);
        let want = (1.0 - rho).powi(k) * tau0 + (1.0 - (1.0 - rho).powi(k)) * tau;
        assert!((table[5] - want).abs() < 1e-6, "k = {k}");
        assert!((table[100 + 5 * 10 + 3] - want).abs() < 1e-6);
    }
    // Nothing else moved.
    assert_eq!(table.iter().filter(|v| **v == tau0).count(), 198);
    // Global update: (1 − α)·τ + Q on the path only.
    let before = table[5];
    rule.global_update(&mut table, &path, 0.5);
    assert!((table[5] - (0.2 * before + 0.5)).abs() < 1e-6);
}

#[test]
fn the_paper_preset_is_literal() {
    let p = ColonyParams::paper();
    assert_eq!(
        (p.alpha, p.rho, p.d, p.ants, p.tau, p.max_iter),
        (0.8, 0.8, 6, 20, 0.01, 1000)
    );
    assert_eq!(p.walk, antik_core::colony::Walk::Sequential);
    assert_eq!(p.encoding, EncodingKind::Paper);
    assert_eq!(p.pheromone, PheromoneModel::Edges);
    assert_eq!(p.reinforce, antik_core::colony::Reinforce::GroupBest);
    assert!(p.local_update && !p.evaporate_rows && !p.relative && p.bounds.is_none());
}

#[test]
fn impossible_parameters_are_refused_by_name() {
    let base = ColonyParams::paper();
    let cases: Vec<(ColonyParams, &str)> = vec![
        (
            ColonyParams {
                d: 1,
                ..base.clone()
            },
            "`d`",
        ),
        (
            ColonyParams {
                d: 8,
                ..base.clone()
            },
            "`d`",
        ),
        (
            ColonyParams {
                ants: 0,
                ..base.clone()
            },
            "`ants`",
        ),
        (
            ColonyParams {
                rho: 0.0,
                ..base.clone()
            },
            "`rho`",
        ),
        (
            ColonyParams {
                rho: 1.5,
                ..base.clone()
            },
            "`rho`",
        ),
        (
            ColonyParams {
                alpha: -0.1,
                ..base.clone()
            },
            "`alpha`",
        ),
        (
            ColonyParams {
                tau: 0.0,
                ..base.clone()
            },
            "`tau`",
        ),
        (
            ColonyParams {
                tau0: f64::NAN,
                ..base.clone()
            },
            "`tau0`",
        ),
        (
            ColonyParams {
                max_iter: 0,
                ..base.clone()
            },
            "`max-iter`",
        ),
        (
            ColonyParams {
                bounds: Some([1.0, 0.5]),
                ..base.clone()
            },
            "`bounds`",
        ),
        (
            ColonyParams {
                taper: 0.0,
                ..base.clone()
            },
            "`taper`",
        ),
    ];
    for (p, name) in cases {
        let e = p.validate().expect_err(name).to_string();
        assert!(e.contains(name), "{e}");
    }
    assert!(ColonyParams::preset("fast").is_err());
}

fn cpu_device() -> antik_cli::bench::Device {
    antik_cli::bench::Device::new(antik::Backend::Cpu).unwrap()
}

#[test]
fn runs_are_deterministic_per_seed() {
    let p = ColonyParams {
        max_iter: 200,
        ..ColonyParams::paper()
    };
    let a = run_paper(&p, 2, 5, &mut cpu_device()).unwrap();
    let b = run_paper(&p, 2, 5, &mut cpu_device()).unwrap();
    let c = run_paper(&p, 2, 6, &mut cpu_device()).unwrap();
    assert_eq!(a.curves, b.curves);
    assert_ne!(a.curves, c.curves);
    // Best-so-far is the error of the highest-F solution, so it is finite after iteration 1.
    assert!(a.curves.iter().all(|c| c.iter().all(|e| e.is_finite())));
}

#[test]
fn paper_preset_lands_where_a_literal_reading_does() {
    // SPEC §1: an independent literal reimplementation ends at a median of roughly
    // 7–9 (sequential) and 2–2.5 (synchronous) after 1000 iterations over 10 seeds.
    let seq = run_paper(&ColonyParams::paper(), 10, 1, &mut cpu_device()).unwrap();
    let med = seq.checkpoints.last().unwrap().median;
    assert!((3.0..15.0).contains(&med), "sequential median {med}");
    let sync = run_paper(&ColonyParams::paper_sync(), 10, 1, &mut cpu_device()).unwrap();
    let med = sync.checkpoints.last().unwrap().median;
    assert!((1.0..5.0).contains(&med), "synchronous median {med}");
}

#[test]
fn tuned_beats_the_papers_1000_iteration_figure() {
    let r = run_paper(&ColonyParams::tuned(), 20, 1, &mut cpu_device()).unwrap();
    let at = |it: usize| {
        r.checkpoints
            .iter()
            .find(|c| c.iteration == it)
            .unwrap()
            .median
    };
    assert!(at(1000) <= 0.0890, "median at 1000: {}", at(1000));
    assert!(at(1000) < at(100), "it must keep improving");
}

#[test]
fn a_secondary_cost_orders_the_converged_ants() {
    // With a secondary cost the converged ants of a step come first, by the cost;
    // without one the order is by error alone.
    use antik_core::colony::{Colony, StopRule};
    use antik_core::kernel::spec::hit;
    use std::sync::Arc;
    let chain = antik_core::robot::builtin("panda").unwrap();
    let free = chain.reduce(&[]).unwrap();
    let targets = antik_cli::bench::random_targets(&chain, 30, 2);
    let params = antik_core::solve::SolveOptions::new().colony;
    let cost = |x: &[f32]| 3.0 + x[0];
    for with in [false, true] {
        let mut c = Colony::new(
            params.clone(),
            free.clone(),
            targets.clone(),
            3,
            StopRule::default(),
        )
        .unwrap();
        if with {
            c = c.with_secondary(Some(Arc::new(move |_, x: &[f32]| cost(x))));
        }
        let mut b = CpuBackend::new();
        c.prepare(&mut b).unwrap();
        c.walk_rank(&mut b).unwrap();
        let done = c.spec().ls_done;
        let (mut ordered_by_cost, mut checked) = (0, 0);
        for s in 0..c.last_active().len() {
            let ants: Vec<_> = c.candidates(s).collect();
            let hits: Vec<_> = ants.iter().filter(|a| hit(&a.score, done)).collect();
            if hits.len() < 2 {
                continue;
            }
            // hits first
            assert!(!with || ants[..hits.len()].iter().all(|a| hit(&a.score, done)));
            let by_cost = hits.windows(2).all(|w| cost(w[0].x) <= cost(w[1].x));
            let by_err = hits.windows(2).all(|w| w[0].score.err <= w[1].score.err);
            if with {
                assert!(by_cost, "slot {s}: converged ants not ordered by the cost");
            } else {
                assert!(by_err, "slot {s}: ants not ordered by error");
            }
            ordered_by_cost += by_cost as usize;
            checked += 1;
        }
        assert!(checked >= 10, "slots with two converged ants: {checked}");
        // Without the cost the error order seldom matches the cost order.
        if !with {
            assert!(ordered_by_cost < checked, "{ordered_by_cost} of {checked}");
        }
    }
}

#[test]
fn the_f32_atan2_is_within_three_ulp_of_f64() {
    // The local search's rotation angle (CPU lanes and shader alike) comes from a
    // polynomial atan2 rather than libm's: checked against f64 over the half plane
    // y ≥ 0, from tiny angles through π.
    use antik_core::kernel::objective::atan2_pos32;
    let mut worst = 0.0f64;
    for i in 0..=2000 {
        let th = std::f64::consts::PI * i as f64 / 2000.0;
        for r in [1e-6, 1e-3, 0.5, 1.0, 3.0] {
            let (y, x) = ((r * th.sin()) as f32, (r * th.cos()) as f32);
            let exact = (y as f64).atan2(x as f64);
            let got = atan2_pos32(y, x) as f64;
            let ulp = (exact.abs().max(1e-30) as f32).to_bits();
            let ulp = (f32::from_bits(ulp + 1) - f32::from_bits(ulp)) as f64;
            worst = worst.max((got - exact).abs() / ulp);
        }
    }
    for th in [1e-9f64, 1e-7, 1e-5] {
        let got = atan2_pos32(th.sin() as f32, th.cos() as f32) as f64;
        assert!((got / th - 1.0).abs() < 1e-6, "small angle {th}: {got}");
    }
    assert_eq!(atan2_pos32(0.0, 1.0), 0.0);
    assert_eq!(atan2_pos32(0.0, -1.0), std::f32::consts::PI);
    assert_eq!(atan2_pos32(1.0, 0.0), std::f32::consts::FRAC_PI_2);
    assert!(worst <= 3.0, "{worst} ulp");
}
