//! The wgpu/WGSL backend (see `shaders/walk.wgsl`).

use super::{Backend, BackendInfo, WalkOutput, WalkTiming};
use crate::colony::WalkSpec;
use crate::error::{Error, Result};
use std::sync::Arc;

/// The GPU backend.
pub struct GpuBackend {}

impl GpuBackend {
    /// Finds an adapter and creates the device.
    pub fn new() -> Result<Self> {
        Err(Error::Gpu("not built yet".into()))
    }
}

impl Backend for GpuBackend {
    fn info(&self) -> BackendInfo {
        unimplemented!()
    }
    fn prepare(&mut self, _spec: Arc<WalkSpec>) -> Result<()> {
        unimplemented!()
    }
    fn walk(&mut self, _p: &[f32], _a: &[u32], _i: u32, _o: &mut WalkOutput) -> Result<WalkTiming> {
        unimplemented!()
    }
}
