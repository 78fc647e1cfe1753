//! Counter-based random numbers: a stateless PCG hash of (seed, problem, iteration,
//! ant, column), identical in Rust and WGSL (`shaders/walk.wgsl`), so the CPU and
//! GPU backends draw the same digits from the same pheromone.

/// The PCG-RXS-M-XS 32-bit output permutation of one LCG step (Jarzynski & Olano 2020).
#[inline(always)]
pub fn pcg_hash(x: u32) -> u32 {
    let state = x.wrapping_mul(747_796_405).wrapping_add(2_891_336_453);
    let word = ((state >> ((state >> 28) + 4)) ^ state).wrapping_mul(277_803_737);
    (word >> 22) ^ word
}

/// Folds a 64-bit user seed into the 32-bit seed the kernels use.
pub fn seed32(seed: u64) -> u32 {
    pcg_hash((seed as u32) ^ pcg_hash((seed >> 32) as u32))
}

/// The 32-bit problem key of a pose at global row `row` of a run: the row itself
/// below 2³², a hash of both halves above. A pose's random stream depends on this
/// key and the seed only, never on where the pose sits in a batch.
#[inline]
pub fn row_key(row: u64) -> u32 {
    let hi = (row >> 32) as u32;
    if hi == 0 {
        row as u32
    } else {
        (row as u32) ^ pcg_hash(hi)
    }
}

/// The key of one ant's walk (`problem` is the problem's key, see [`row_key`]).
#[inline(always)]
pub fn ant_key(seed: u32, problem: u32, iteration: u32, ant: u32) -> u32 {
    pcg_hash(pcg_hash(pcg_hash(pcg_hash(seed) ^ problem) ^ iteration) ^ ant)
}

/// 32 random bits for one column of an ant's walk.
#[inline(always)]
pub fn column_bits(key: u32, column: u32) -> u32 {
    pcg_hash(key ^ column.wrapping_mul(0x9E37_79B9))
}

/// The top 24 bits as a float in [0, 1), exactly (`bits >> 8` × 2⁻²⁴).
#[inline(always)]
pub fn unit_f32(bits: u32) -> f32 {
    (bits >> 8) as f32 * (1.0 / 16_777_216.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unit_is_in_range_and_spread() {
        let mut hist = [0u32; 10];
        for i in 0..100_000u32 {
            let u = unit_f32(column_bits(ant_key(7, 0, 1, i), 3));
            assert!((0.0..1.0).contains(&u));
            hist[(u * 10.0) as usize] += 1;
        }
        for h in hist {
            assert!((9_500..10_500).contains(&h), "{hist:?}");
        }
    }

    #[test]
    fn known_values() {
        // Pinned so that a change to the generator (which would break CPU/GPU parity
        // with older shaders and recorded seeds) is noticed.
        assert_eq!(pcg_hash(0), 129_708_002);
        assert_eq!(pcg_hash(1), 2_831_084_092);
    }
}
