// The tile pass: Keeter's MPR (2020) carried to 4D, as the CPU backend's
// src/render/tiles.rs does it, in f32, one level deep (docs/method.md,
// "Screen-space tiles on the GPU"). In the module of the whole shader
// only, since it calls the fields' interval code.
//
// In: the frame, the dispatch's tile, the params and the surfaces. Out:
// per screen tile and surface, the record of live_segments.wgsl.
//
// One workgroup per screen tile, one lane per t-segment. For each surface
// the lanes first cast the tile's rays (the very `camera_ray` and
// `to_local` of the ray cast) and gather, over those that meet the
// surface's domain, the bounds of their origins and directions in the
// surface's coordinates, their first entry t0, last exit t1 and longest
// sample interval `step`. Lane q's segment [s0, s1] of [t0, t1] then
// reaches [s0 - step / 4, s1 + 5 step / 4]: a sample interval that starts
// in the segment widened by the guard (INTERVAL_GUARD, 1/16, four times
// over for rounding) ends at most an interval and a guard after it. Its
// box is origin + [a, b] * direction in interval arithmetic (t >= 0),
// which holds each ray's exact points there; widened by 1e-5 of the
// coordinates' size, hundreds of ULP, it holds the points the ray cast
// computes (whose rays and sample parameters may round differently in
// another pipeline by a few ULP), clipped to the domain as widened. The
// segment is live unless `field_interval` (rounded outward,
// interval.wgsl) over the box excludes 0; a NaN bound holds 0.

// The tile's gathered bounds, as order-preserving u32s (`ordered`):
// origin lo (0-3) and hi (4-7), direction lo (8-11) and hi (12-15), t0,
// t1, step.
const BOUND_SLOTS: u32 = 19u;
var<workgroup> tile_bounds: array<atomic<u32>, BOUND_SLOTS>;
var<workgroup> tile_mask: array<atomic<u32>, 2>;

// A float's bits, turned so that unsigned order is the floats' order.
fn ordered(x: f32) -> u32 {
    let bits = bitcast<u32>(x);
    return select(bits | 0x80000000u, ~bits, (bits & 0x80000000u) != 0u);
}

fn unordered(u: u32) -> f32 {
    return bitcast<f32>(select(~u, u & 0x7fffffffu, (u & 0x80000000u) != 0u));
}

fn gather_min(slot: u32, x: f32) {
    atomicMin(&tile_bounds[slot], ordered(x));
}

fn gather_max(slot: u32, x: f32) {
    atomicMax(&tile_bounds[slot], ordered(x));
}

fn gathered(slot: u32) -> f32 {
    return unordered(atomicLoad(&tile_bounds[slot]));
}

fn gathered4(slot: u32) -> vec4<f32> {
    return vec4<f32>(gathered(slot), gathered(slot + 1u), gathered(slot + 2u), gathered(slot + 3u));
}

// Gathers the ray of pixel (x, y) of the screen tile at `corner` into the
// bounds, if it meets surface `index`'s domain.
fn gather_ray(index: u32, corner: vec2<u32>, x: u32, y: u32) {
    let surface = surfaces[index];
    let ray = to_local(camera_ray(tile.origin.x + corner.x + x, tile.origin.y + corner.y + y),
                       surface.rotate);
    let span = ray_box(slabs(ray), surface.domain_lo, surface.domain_hi);
    if !(span.x <= span.y) {
        return;
    }
    for (var axis = 0u; axis < 4u; axis++) {
        gather_min(axis, ray.origin[axis]);
        gather_max(4u + axis, ray.origin[axis]);
        gather_min(8u + axis, ray.dir[axis]);
        gather_max(12u + axis, ray.dir[axis]);
    }
    gather_min(16u, span.x);
    gather_max(17u, span.y);
    gather_max(18u, (span.y - span.x) / f32(frame.samples));
}

// Whether segment `q` of the gathered bounds may hold a root of surface
// `index`.
fn segment_live(index: u32, q: u32) -> bool {
    let surface = surfaces[index];
    let t0 = gathered(16u);
    let t1 = gathered(17u);
    let step = gathered(18u);
    let a = max(segment_start(t0, t1, q) - 0.25 * step, t0);
    let b = min(segment_start(t0, t1, q + 1u) + 1.25 * step, t1);
    let origin_lo = gathered4(0u);
    let origin_hi = gathered4(4u);
    let dir_lo = gathered4(8u);
    let dir_hi = gathered4(12u);
    let ends = array<vec4<f32>, 4>(a * dir_lo, a * dir_hi, b * dir_lo, b * dir_hi);
    let along_lo = min(min(ends[0], ends[1]), min(ends[2], ends[3]));
    let along_hi = max(max(ends[0], ends[1]), max(ends[2], ends[3]));
    let size = max(abs(origin_lo), abs(origin_hi)) + b * max(abs(dir_lo), abs(dir_hi));
    let margin = 1e-5 * size + vec4<f32>(1e-30);
    let lo = max(origin_lo + along_lo, surface.domain_lo) - margin;
    let hi = min(origin_hi + along_hi, surface.domain_hi) + margin;
    let enclosure = field_interval(index, lo, hi);
    return !(enclosure.x > 0.0 || enclosure.y < 0.0);
}

@compute @workgroup_size(64)
fn screen_tiles(@builtin(workgroup_id) group: vec3<u32>,
                @builtin(local_invocation_index) lane: u32) {
    let corner = group.xy * SCREEN_TILE;
    let size = min(tile.size - corner, vec2<u32>(SCREEN_TILE));
    for (var index = 0u; index < SURFACE_COUNT; index++) {
        if lane < BOUND_SLOTS {
            // Slots 0-3, 8-11 and 16 gather minima, the others maxima.
            let minimum = lane == 16u || (lane < 16u && (lane & 4u) == 0u);
            atomicStore(&tile_bounds[lane], select(0u, 0xffffffffu, minimum));
        }
        if lane < 2u {
            atomicStore(&tile_mask[lane], 0u);
        }
        workgroupBarrier();
        for (var k = lane; k < SCREEN_TILE * SCREEN_TILE; k += 64u) {
            let x = k % SCREEN_TILE;
            let y = k / SCREEN_TILE;
            if x < size.x && y < size.y {
                gather_ray(index, corner, x, y);
            }
        }
        workgroupBarrier();
        let t0 = gathered(16u);
        let t1 = gathered(17u);
        if t0 <= t1 && segment_live(index, lane) {
            atomicOr(&tile_mask[lane / 32u], 1u << (lane % 32u));
        }
        workgroupBarrier();
        if lane == 0u {
            let record = vec4<u32>(atomicLoad(&tile_mask[0]), atomicLoad(&tile_mask[1]),
                                   bitcast<u32>(t0), bitcast<u32>(t1));
            live[live_index(corner.x, corner.y, index)] = record;
        }
        workgroupBarrier();
    }
}
