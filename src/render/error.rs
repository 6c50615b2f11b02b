//! Why a render stops: the GPU's errors and the engine's.
//!
//! In: what the backends, the trees, the look and the overrides report.
//! Out: [`GpuError`] and [`EngineError`], with the messages imp4c prints.
//! What holds: they sit below the renderer, the GPU backend and the
//! engine, which all return them, so that none of those imports another
//! for its error type.

use std::time::Duration;

use crate::codegen::wgsl::{InvalidShader, MAX_SHADER_NODES};
use crate::ir::settings::SettingError;
use crate::ir::LookError;
use crate::tree16::TreeError;

#[derive(Clone, Debug, PartialEq, Eq)]
pub enum GpuError {
    /// No adapter: no GPU and no software Vulkan driver (lavapipe).
    NoAdapter,
    /// The adapter refused a device.
    Device(String),
    /// The generated shader failed naga's validation: a bug in imp4.
    InvalidShader(InvalidShader),
    /// The trees need more storage than one buffer binding may hold.
    TreeTooLarge { bytes: u64, limit: u64 },
    /// The fields are too large to compile into a shader in reasonable time.
    FieldTooLarge { nodes: usize },
    /// The surfaces do not fit in one storage buffer binding.
    TooManySurfaces { surfaces: usize, limit: usize },
    /// An error the device reported while building or running.
    Runtime(String),
    /// A wait for the device passed its limit ([`tile_timeout`]).
    Timeout { limit: Duration },
}

impl std::fmt::Display for GpuError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            GpuError::NoAdapter => write!(
                f,
                "no GPU adapter found (without a GPU, Mesa's lavapipe provides one: \
                 apt-get install mesa-vulkan-drivers); use --backend cpu"
            ),
            GpuError::Device(message) => write!(f, "the GPU refused a device: {message}"),
            GpuError::InvalidShader(invalid) => invalid.fmt(f),
            GpuError::TreeTooLarge { bytes, limit } => write!(
                f,
                "the 16-trees need {bytes} bytes on the GPU, more than its limit of {limit} \
                 for one buffer: lower `tree_depth` (or pass --tree-depth), or use --backend cpu"
            ),
            GpuError::FieldTooLarge { nodes } => write!(
                f,
                "the fields and their gradients have {nodes} nodes, more than the GPU backend \
                 compiles ({MAX_SHADER_NODES}): use --backend cpu"
            ),
            GpuError::TooManySurfaces { surfaces, limit } => write!(
                f,
                "the scene has {surfaces} surfaces, and the GPU backend takes at most {limit} \
                 on this GPU: use --backend cpu"
            ),
            GpuError::Runtime(message) => write!(f, "the GPU reported an error: {message}"),
            GpuError::Timeout { limit } => write!(
                f,
                "the GPU did not finish a tile within {} s (the limit for one tile; \
                 IMP4_GPU_TIMEOUT_MS sets it in milliseconds): lower `samples`, `bisection` \
                 or `tree_depth`, or use --backend cpu",
                limit.as_secs_f64()
            ),
        }
    }
}

impl std::error::Error for GpuError {}

/// Why the engine stopped.
#[derive(Clone, Debug, PartialEq)]
pub enum EngineError {
    /// A 16-tree outgrew its budget.
    Tree(TreeError),
    /// The GPU failed where [`fall_back`] does not go on on the CPU.
    Gpu(GpuError),
    /// The params break a rule of the look (a degenerate camera, a colour
    /// out of range); nothing was changed.
    Look(LookError),
    /// An override outside the settings table's limits.
    Setting(SettingError),
    /// The render was asked to stop ([`super::Engine::set_stop`]).
    Stopped,
}

impl std::fmt::Display for EngineError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            EngineError::Tree(error) => error.fmt(f),
            EngineError::Gpu(error) => error.fmt(f),
            EngineError::Look(error) => error.fmt(f),
            EngineError::Setting(error) => error.fmt(f),
            EngineError::Stopped => f.write_str("the render was stopped"),
        }
    }
}

impl From<LookError> for EngineError {
    fn from(error: LookError) -> EngineError {
        EngineError::Look(error)
    }
}

impl std::error::Error for EngineError {}

impl From<SettingError> for EngineError {
    fn from(error: SettingError) -> EngineError {
        EngineError::Setting(error)
    }
}

impl From<TreeError> for EngineError {
    fn from(error: TreeError) -> EngineError {
        EngineError::Tree(error)
    }
}

impl From<GpuError> for EngineError {
    fn from(error: GpuError) -> EngineError {
        EngineError::Gpu(error)
    }
}
