// The tile pass: Keeter's MPR (2020) carried to 4D, as the CPU backend's
// src/render/tiles.rs does it, in f32, one level deep (docs/method.md,
// "Screen-space tiles on the GPU"). In the module of the whole shader
// only, since it calls the fields' interval code.
//
// In: the frame, the dispatch's tile, the params and the surfaces. Out:
// per screen tile and surface, the record of live_segments.wgsl.
//
// One workgroup per screen tile and surface, one lane per t-segment. The
// lanes first cast the tile's rays (the very `camera_ray` and
// `to_local` of the ray cast) and gather (a tree reduction), over those
// that meet the surface's domain, the bounds of their origins and
// directions in the surface's coordinates, their first entry t0, last exit t1 and longest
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

// Per lane, then (after `reduce_bounds`) for the whole tile in lane 0's
// slot: the bounds of the rays' origins and directions, and (t0, t1,
// step, 0). A tree reduction in workgroup memory: with workgroup atomics,
// 19 a ray, lavapipe's tile pass took 0.11 to 0.30 s a 512 x 512 frame,
// against 0.03 to 0.05 s so (docs/performance.md).
var<workgroup> origin_lo: array<vec4<f32>, 64>;
var<workgroup> origin_hi: array<vec4<f32>, 64>;
var<workgroup> dir_lo: array<vec4<f32>, 64>;
var<workgroup> dir_hi: array<vec4<f32>, 64>;
var<workgroup> spans: array<vec4<f32>, 64>;
// Per lane, the bit of its segment in the 64-bit mask, then the mask.
var<workgroup> masks: array<vec2<u32>, 64>;

// Gathers into lane `lane`'s slots the rays of its pixels of the screen
// tile at `corner` (`size` of them across and down) that meet surface
// `index`'s domain.
fn gather_rays(index: u32, corner: vec2<u32>, size: vec2<u32>, lane: u32) {
    let surface = surfaces[index];
    var o_lo = vec4<f32>(FAR);
    var o_hi = vec4<f32>(-FAR);
    var d_lo = vec4<f32>(FAR);
    var d_hi = vec4<f32>(-FAR);
    var t = vec4<f32>(FAR, -FAR, 0.0, 0.0);
    for (var k = lane; k < SCREEN_TILE * SCREEN_TILE; k += 64u) {
        let x = k % SCREEN_TILE;
        let y = k / SCREEN_TILE;
        if x >= size.x || y >= size.y {
            continue;
        }
        let ray = to_local(camera_ray(tile.origin.x + corner.x + x,
                                      tile.origin.y + corner.y + y), surface.rotate);
        let span = ray_box(slabs(ray), surface.domain_lo, surface.domain_hi);
        if !(span.x <= span.y) {
            continue;
        }
        o_lo = min(o_lo, ray.origin);
        o_hi = max(o_hi, ray.origin);
        d_lo = min(d_lo, ray.dir);
        d_hi = max(d_hi, ray.dir);
        t = vec4<f32>(min(t.x, span.x), max(t.y, span.y),
                      max(t.z, (span.y - span.x) / f32(frame.samples)), 0.0);
    }
    origin_lo[lane] = o_lo;
    origin_hi[lane] = o_hi;
    dir_lo[lane] = d_lo;
    dir_hi[lane] = d_hi;
    spans[lane] = t;
}

// Folds every lane's gathered bounds into lane 0's slots.
fn reduce_bounds(lane: u32) {
    for (var stride = 32u; stride > 0u; stride /= 2u) {
        if lane < stride {
            let other = lane + stride;
            origin_lo[lane] = min(origin_lo[lane], origin_lo[other]);
            origin_hi[lane] = max(origin_hi[lane], origin_hi[other]);
            dir_lo[lane] = min(dir_lo[lane], dir_lo[other]);
            dir_hi[lane] = max(dir_hi[lane], dir_hi[other]);
            let a = spans[lane];
            let b = spans[other];
            spans[lane] = vec4<f32>(min(a.x, b.x), max(a.y, b.y), max(a.z, b.z), 0.0);
        }
        workgroupBarrier();
    }
}

// Folds every lane's bit into lane 0's mask.
fn reduce_mask(lane: u32) {
    for (var stride = 32u; stride > 0u; stride /= 2u) {
        if lane < stride {
            masks[lane] = masks[lane] | masks[lane + stride];
        }
        workgroupBarrier();
    }
}

// Whether segment `q` of the gathered bounds (lane 0's slots) may hold
// a root of surface `index`.
fn segment_live(index: u32, q: u32) -> bool {
    let surface = surfaces[index];
    let t0 = spans[0].x;
    let t1 = spans[0].y;
    let step = spans[0].z;
    let a = max(segment_start(t0, t1, q) - 0.25 * step, t0);
    let b = min(segment_start(t0, t1, q + 1u) + 1.25 * step, t1);
    let o_lo = origin_lo[0];
    let o_hi = origin_hi[0];
    let d_lo = dir_lo[0];
    let d_hi = dir_hi[0];
    let ends = array<vec4<f32>, 4>(a * d_lo, a * d_hi, b * d_lo, b * d_hi);
    let along_lo = min(min(ends[0], ends[1]), min(ends[2], ends[3]));
    let along_hi = max(max(ends[0], ends[1]), max(ends[2], ends[3]));
    let size = max(abs(o_lo), abs(o_hi)) + b * max(abs(d_lo), abs(d_hi));
    let margin = 1e-5 * size + vec4<f32>(1e-30);
    let lo = max(o_lo + along_lo, surface.domain_lo) - margin;
    let hi = min(o_hi + along_hi, surface.domain_hi) + margin;
    let enclosure = field_interval(index, lo, hi);
    return !(enclosure.x > 0.0 || enclosure.y < 0.0);
}

@compute @workgroup_size(64)
fn screen_tiles(@builtin(workgroup_id) group: vec3<u32>,
                @builtin(local_invocation_index) lane: u32) {
    let corner = group.xy * SCREEN_TILE;
    let size = min(tile.size - corner, vec2<u32>(SCREEN_TILE));
    let bit = select(vec2<u32>(0u, 1u << (lane - 32u)), vec2<u32>(1u << lane, 0u), lane < 32u);
    // One surface a workgroup (group.z), not a loop over them: SwiftShader
    // (Chromium's WebGPU without a GPU) took minutes to compile, and then
    // lost the device, where the loop held interval code whose branches
    // are invariant in it (a param's sin and cos times a coordinate).
    let index = group.z;
    gather_rays(index, corner, size, lane);
    workgroupBarrier();
    reduce_bounds(lane);
    let t = spans[0];
    var mask = vec2<u32>(0u);
    if t.x <= t.y && segment_live(index, lane) {
        mask = bit;
    }
    masks[lane] = mask;
    workgroupBarrier();
    reduce_mask(lane);
    if lane == 0u {
        live[live_index(corner.x, corner.y, index)] =
            vec4<u32>(masks[0], bitcast<u32>(t.x), bitcast<u32>(t.y));
    }
}
