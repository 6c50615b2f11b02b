//! The GPU's screen-space tiles (docs/method.md, "Screen-space tiles on
//! the GPU"): the tile pass of screen_tiles.wgsl, dispatched before each
//! ray-cast dispatch, and what `-v` reports of it.
//!
//! In: the dispatch's tile size and the scene's surface count. Out: the
//! tile pass's dispatch size, the bytes of its records (one `vec4<u32>`
//! per screen tile and surface, live_segments.wgsl), and [`GpuTileStats`]
//! counted from the records read back with the pixels.
//!
//! What holds: the tile pass only decides which sample intervals the ray
//! cast evaluates (live_segments.wgsl says why no root is lost), so a
//! picture with tiles is the picture of the ray cast without them, byte
//! for byte, in both root modes (tests/gpu_tiles.rs).

use crate::codegen::wgsl::{SCREEN_TILE, SEGMENTS};

/// Bytes of one record: four `u32`s.
pub(super) const RECORD_BYTES: u64 = 16;

/// The screen tiles across and down a dispatch of `size` pixels: the
/// tile pass's workgroups in x and y (z is the surface).
pub(super) fn screen_tiles(size: (u32, u32)) -> (u32, u32) {
    (size.0.div_ceil(SCREEN_TILE), size.1.div_ceil(SCREEN_TILE))
}

/// The bytes of the records of a dispatch of `size` pixels and `surfaces`
/// surfaces.
pub(super) fn record_bytes(size: (u32, u32), surfaces: usize) -> u64 {
    let (across, down) = screen_tiles(size);
    u64::from(across * down) * surfaces as u64 * RECORD_BYTES
}

/// What the tile pass decided, for `-v`: level 0 counts screen tiles of
/// [`SCREEN_TILE`]² pixels (tested where a ray meets the surface's
/// domain, live where a segment is), level 1 their t-segments
/// ([`SEGMENTS`] a tested tile), summed over surfaces and dispatches.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct GpuTileStats {
    pub tested: [u64; 2],
    pub live: [u64; 2],
}

impl GpuTileStats {
    /// Counts one record, as the tile pass wrote it: (mask of segments
    /// 0-31, of 32-63, t0's bits, t1's bits).
    pub(super) fn count(&mut self, record: [u32; 4]) {
        let (t0, t1) = (f32::from_bits(record[2]), f32::from_bits(record[3]));
        // A tile no ray of which meets the domain has t0 > t1.
        if t0 > t1 {
            return;
        }
        let live = u64::from(record[0].count_ones() + record[1].count_ones());
        self.tested[0] += 1;
        self.tested[1] += u64::from(SEGMENTS);
        self.live[0] += u64::from(live > 0);
        self.live[1] += live;
    }
}
