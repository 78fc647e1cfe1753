//! Host twins of the shader's structs (`shaders/walk.wgsl`). Keep in sync.

/// The shader's `Params` uniform.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Params {
    /// Active slots in this dispatch.
    pub problems: u32,
    /// Ants per problem.
    pub ants: u32,
    /// Free variables.
    pub vars: u32,
    /// Digits per variable.
    pub digits: u32,
    /// Columns of a path.
    pub columns: u32,
    /// u32 words of a packed path.
    pub words: u32,
    /// Iteration (1-based).
    pub iteration: u32,
    /// 32-bit seed.
    pub seed: u32,
    /// Encoding code.
    pub encoding: u32,
    /// Pheromone model code.
    pub model: u32,
    /// Pheromone values per problem.
    pub table_len: u32,
    /// Invocations per row of the 2-D dispatch grid.
    pub row_stride: u32,
    /// Local-search steps per ant (0 = none).
    pub local_steps: u32,
    /// Initial damping λ of the local search.
    pub lambda: f32,
    /// The local search stops below this squared error.
    pub ls_done: f32,
    /// The local search stops as stalled above this ratio (0 = never).
    pub ls_stall: f32,
    /// Partial poses: the mask of x, y, z in the target's frame; `[3]` = 1 when
    /// partial.
    pub mask_p: [f32; 4],
    /// Partial poses: the mask of rx, ry, rz; `[3]` = 1 + the free rotation axis
    /// when exactly one is free (the swing), else 0.
    pub mask_r: [f32; 4],
    /// The model's collision spheres (0 without a world in the kernel).
    pub spheres: u32,
    /// The world's obstacles in the kernel (0: none).
    pub shapes: u32,
    /// Pairs of links in the kernel's self-collision checks (0: none).
    pub links: u32,
    /// The local search's activation margin (metres).
    pub margin: f32,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::encoding::VarCodec32;
    use crate::math::Iso32;

    #[test]
    fn sizes_match_the_shader() {
        assert_eq!(std::mem::size_of::<Params>(), 112);
        assert_eq!(
            std::mem::size_of::<Params>() % 16,
            0,
            "uniforms are 16-byte multiples"
        );
        assert_eq!(std::mem::size_of::<VarCodec32>(), 32);
        assert_eq!(std::mem::size_of::<Iso32>(), 48);
        assert_eq!(std::mem::align_of::<Iso32>(), 4);
    }
}
