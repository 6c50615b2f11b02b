// The screen-space tiles' record, and how the ray cast reads it: in every
// pipeline's module. The tile pass (screen_tiles.wgsl, in the module of the
// whole shader) writes it; `main` (raycast.wgsl) reads it when
// `frame.screen_tiles` is 1 (docs/method.md, "Screen-space tiles on the
// GPU").
//
// A screen tile is a block of SCREEN_TILE x SCREEN_TILE pixels of the
// dispatch's tile (cut short at its right and lower edges) times, per
// surface, the t-range [t0, t1] from the first entry to the last exit of
// its rays into the surface's domain, cut into SEGMENTS equal t-segments.
// Its record for a surface is (live mask of the segments 0-31, of the
// segments 32-63, t0's bits, t1's bits); a segment is live unless the
// field's enclosure over the box its rays reach there excludes 0. A tile
// where no ray meets the domain has no live segment.
//
// What holds: the ray cast searches, of each live run of segments, the
// sample intervals that `scan_leaf` picks for its t-range; an interval it
// does not pick starts in a dead segment (the segments partition [t0, t1],
// and every sample parameter lies in it), whose box holds the whole
// interval's points (screen_tiles.wgsl), so F has no sign change there and
// no enclosure over a part of it holds 0: plain sampling finds no root in
// it either.

const SCREEN_TILE: u32 = 16u;
const SEGMENTS: u32 = 64u;

// Per screen tile of the dispatch, row by row, then per surface: the
// record above.
@group(0) @binding(11) var<storage, read_write> live: array<vec4<u32>>;

// The record's index of pixel (x, y) of the dispatch's tile and surface `index`.
fn live_index(x: u32, y: u32, index: u32) -> u32 {
    let across = (tile.size.x + SCREEN_TILE - 1u) / SCREEN_TILE;
    return ((y / SCREEN_TILE) * across + x / SCREEN_TILE) * SURFACE_COUNT + index;
}

// Where segment `q` of [t0, t1] starts (q = SEGMENTS: where the last ends):
// the same floats in the tile pass and the ray cast.
fn segment_start(t0: f32, t1: f32, q: u32) -> f32 {
    if q == SEGMENTS {
        return t1;
    }
    return t0 + f32(q) * ((t1 - t0) / f32(SEGMENTS));
}

// The first set bit of the 64-bit mask at or after `start`, or SEGMENTS.
fn next_set(mask: vec2<u32>, start: u32) -> u32 {
    if start < 32u {
        let low = mask.x & (0xffffffffu << start);
        if low != 0u {
            return countTrailingZeros(low);
        }
        if mask.y != 0u {
            return 32u + countTrailingZeros(mask.y);
        }
        return SEGMENTS;
    }
    if start >= SEGMENTS {
        return SEGMENTS;
    }
    let high = mask.y & (0xffffffffu << (start - 32u));
    return select(SEGMENTS, 32u + countTrailingZeros(high), high != 0u);
}

// Searches the live runs of segments of `record`, front to back, until
// the scan finds its first root or reaches its limit.
fn scan_live(scan: ptr<function, Scan>, record: vec4<u32>) {
    let mask = record.xy;
    let t0 = bitcast<f32>(record.z);
    let t1 = bitcast<f32>(record.w);
    var q = next_set(mask, 0u);
    loop {
        if q >= SEGMENTS {
            return;
        }
        let end = next_set(~mask, q);
        let start = segment_start(t0, t1, q);
        if start >= (*scan).limit {
            return;
        }
        scan_leaf(scan, start, segment_start(t0, t1, end));
        if (*scan).done {
            return;
        }
        q = next_set(mask, end);
    }
}
