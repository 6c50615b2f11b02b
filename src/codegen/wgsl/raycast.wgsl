// The fixed part of every scene's shader: ray setup, 16-tree traversal,
// sampled and certified roots, refinement and shading, the same algorithm
// as the CPU reference renderer (src/render/mod.rs, src/render/cpu.rs and
// src/render/roots.rs), in f32.
//
// The generator (src/codegen/wgsl/mod.rs) puts in front of this file what
// depends on the scene: the constants SURFACE_COUNT, LIGHT_SLOTS, PARAM_SLOTS,
// SILHOUETTE_COS, BOUNDARY_PIXELS, INTERVAL_GUARD, ROOT_TOLERANCE, ROOT_TOLERANCE_RELATIVE,
// MAX_TREE_DEPTH, MAX_SPLITS and MAX_PARTS, and the functions
// `field_value(surface, p)` and `field_gradient(surface, p)` (and, in the
// module of certified pipelines, `field_interval(surface, lo, hi)`), which
// read the params from `params`. `may_vanish` and `certified_root` come
// from certified.wgsl, or from sampled.wgsl's stand-ins.

// Certified roots (true) or sampled ones: a pipeline constant, one
// pipeline per mode, so that a sampled pipeline does not carry the
// certified search (its interval code and stack made lavapipe's sampled
// frames 7 times slower when the mode was a uniform); its module has
// sampled.wgsl's stand-ins and no interval code at all.
override CERTIFIED: bool = false;

// Changes with the camera or the image size: written every frame.
struct Frame {
    origin: vec4<f32>,
    right: vec4<f32>,
    up: vec4<f32>,
    over: vec4<f32>,
    back: vec4<f32>,
    background: vec4<f32>,
    ambient: vec4<f32>,
    // rgb; w is 1 when the highlight is drawn, 0 when the scene says `off`.
    silhouette: vec4<f32>,
    boundary: vec4<f32>,
    // The image's size; a retina of side N is N x N^2, its N layers of
    // N x N voxels one below the other (src/render/camera.rs).
    size: vec2<u32>,
    // 1 for a slice view, N for a retina.
    layers: u32,
    // `a` of the camera contract: tan(fov / 2), or height / 2.
    half_height: f32,
    orthographic: u32,
    samples: u32,
    bisection: u32,
    light_count: u32,
    // +inf and NaN, for the constants that WGSL cannot write as literals.
    infinity: f32,
    not_a_number: f32,
    // 1 when the tile pass ran before this dispatch and rays search only
    // its live t-segments (live_segments.wgsl) instead of walking the trees.
    screen_tiles: u32,
}

// One dispatch's pixels: the rectangle at `origin` of `size` pixels.
struct Tile {
    origin: vec2<u32>,
    size: vec2<u32>,
}

struct Surface {
    // Maps the surface's own coordinates to world coordinates (orthonormal).
    rotate: mat4x4<f32>,
    domain_lo: vec4<f32>,
    domain_hi: vec4<f32>,
    ambient: vec4<f32>,
    diffuse: vec4<f32>,
    specular: vec4<f32>,
    // ka, kd, ks, shininess.
    phong: vec4<f32>,
    // The index of the tree's root in `cells`, and the tree's depth.
    root_cell: u32,
    tree_depth: u32,
}

struct Light {
    // A point light's position, or a directional light's direction of travel.
    vector: vec4<f32>,
    // rgb; w is 1 for a point light, 0 for a directional one.
    color: vec4<f32>,
}

// Every buffer is storage, none uniform: Mesa's lavapipe specializes a
// shader on the uniform values it branches on, recompiling it at every
// dispatch and keeping each variant until the pipeline is dropped (about
// 0.6 MB a tile, issue 9); it never does that for storage buffers.
@group(0) @binding(0) var<storage, read> frame: Frame;
@group(0) @binding(1) var<storage, read> tile: Tile;
@group(0) @binding(2) var<storage, read> params: array<vec4<f32>, PARAM_SLOTS>;
@group(0) @binding(3) var<storage, read> surfaces: array<Surface, SURFACE_COUNT>;
@group(0) @binding(4) var<storage, read> lights: array<Light, LIGHT_SLOTS>;
// Every surface's 16-tree, level after level, three words a cell: the
// index of its first kept child, the mask of its kept children (bit c is
// child c, whose bit a says "upper half along axis a"; kept children are
// contiguous, in order of c) and the index of its parent.
@group(0) @binding(5) var<storage, read> cells: array<u32>;
// Per pixel of the tile: the linear colour and the depth (-1 for a miss).
@group(0) @binding(6) var<storage, read_write> pixels: array<vec4<f32>>;

const NO_ROOT: f32 = -1.0;
const NO_SURFACE: u32 = 0xffffffffu;
// Stands in for +inf, which WGSL cannot write.
const FAR: f32 = 3.0e38;

struct Ray {
    origin: vec4<f32>,
    dir: vec4<f32>,
}

// The camera contract (src/render/camera.rs): pixel (i, j), i from the left,
// j from the top; in a retina, row j is row j % N of layer j / N, whose
// offset along over' is left out where it is 0, as on the CPU.
fn camera_ray(i: u32, j: u32) -> Ray {
    let layer_height = frame.size.y / frame.layers;
    let w = f32(frame.size.x);
    let h = f32(layer_height);
    let a = frame.half_height;
    let s = (2.0 * (f32(i) + 0.5) / w - 1.0) * a * (w / h);
    let t = (1.0 - 2.0 * (f32(j % layer_height) + 0.5) / h) * a;
    var o = 0.0;
    if frame.layers > 1u {
        o = (2.0 * (f32(j / layer_height) + 0.5) / f32(frame.layers) - 1.0) * a;
    }
    if frame.orthographic == 1u {
        var origin = frame.origin + s * frame.right + t * frame.up;
        if o != 0.0 {
            origin += o * frame.over;
        }
        return Ray(origin, -frame.back);
    }
    var dir = -frame.back + s * frame.right + t * frame.up;
    if o != 0.0 {
        dir += o * frame.over;
    }
    return Ray(frame.origin, normalize(dir));
}

// A ray prepared for slab tests: its reciprocal direction, and which
// components are zero. A ray parallel to a slab lies inside it or not; one
// lying in a plane counts as just below it (src/render/mod.rs, `Slabs`), so
// of two cells sharing that face it enters the lower one.
struct Slabs {
    origin: vec4<f32>,
    inverse: vec4<f32>,
    parallel: vec4<bool>,
}

fn slabs(ray: Ray) -> Slabs {
    let parallel = ray.dir == vec4<f32>(0.0);
    return Slabs(ray.origin, 1.0 / select(ray.dir, vec4<f32>(1.0), parallel), parallel);
}

// The t-range where the ray is inside the box, clipped to t >= 0; empty
// when x > y.
fn ray_box(ray: Slabs, lo: vec4<f32>, hi: vec4<f32>) -> vec2<f32> {
    if any(ray.parallel & ((ray.origin <= lo) | (ray.origin > hi))) {
        return vec2<f32>(1.0, 0.0);
    }
    return slab_range(ray, (lo - ray.origin) * ray.inverse, (hi - ray.origin) * ray.inverse);
}

fn sign_change(a: f32, b: f32) -> bool {
    return (a <= 0.0 && b > 0.0) || (a > 0.0 && b <= 0.0);
}

// The sampler of one ray and surface: the span's sample intervals, of
// which the leaves pick those to evaluate, in order.
struct Scan {
    surface: u32,
    ray: Ray,
    enter: f32,
    step: f32,
    limit: f32,
    // The first interval not yet evaluated.
    next: u32,
    // F at sample `last_k`, or last_k = NO_SURFACE.
    last_k: u32,
    last_f: f32,
    // Set when the scan is over; `root` is then the root or NO_ROOT.
    done: bool,
    root: f32,
}

fn value_at(scan: ptr<function, Scan>, t: f32) -> f32 {
    return field_value((*scan).surface, (*scan).ray.origin + t * (*scan).ray.dir);
}

// roots::refine: at most `bisection` evaluations of false position, the
// chord kept tolerance / 2 inside the bracket, with the Anderson-Björck
// rule, halving where the bracket has not halved in three steps, stopping
// once the bracket is at most `tolerance` long.
fn refine(scan: ptr<function, Scan>, a: vec2<f32>, b: vec2<f32>, tolerance: f32) -> f32 {
    var lo = a.x;
    var f_lo = a.y;
    var hi = b.x;
    var f_hi = b.y;
    let lo_inside = f_lo <= 0.0;
    // 0: neither end moved by the last chord, 1: lo, 2: hi.
    var moved = 0u;
    // The bracket's length one, two and three steps ago.
    var lengths = vec3<f32>(frame.infinity);
    for (var k = 0u; k < frame.bisection; k++) {
        let length = hi - lo;
        if length <= tolerance {
            break;
        }
        let chord = lo - f_lo * length / (f_hi - f_lo);
        let halve = length > 0.5 * lengths.z || !(lo < chord && chord < hi);
        let margin = 0.5 * tolerance;
        let t = select(clamp(chord, lo + margin, hi - margin), 0.5 * (lo + hi), halve);
        lengths = vec3<f32>(length, lengths.xy);
        let value = value_at(scan, t);
        if value == 0.0 {
            return t;
        }
        if (value <= 0.0) == lo_inside {
            if moved == 1u {
                f_hi *= scale(value, f_lo);
            }
            lo = t;
            f_lo = value;
            moved = select(1u, 0u, halve);
        } else {
            if moved == 2u {
                f_lo *= scale(value, f_hi);
            }
            hi = t;
            f_hi = value;
            moved = select(2u, 0u, halve);
        }
    }
    return 0.5 * (lo + hi);
}

// roots::scale: the Anderson-Björck factor.
fn scale(latest: f32, kept: f32) -> f32 {
    let m = 1.0 - latest / kept;
    return select(0.5, m, m > 0.0);
}

// Searches the sample intervals that overlap a leaf's t-range [t0, t1],
// widened by INTERVAL_GUARD of an interval against rounding, by the
// frame's root rule, and stops at the first root.
fn scan_leaf(scan: ptr<function, Scan>, t0: f32, t1: f32) {
    let samples = i32(frame.samples);
    let step = (*scan).step;
    let first = max(i32(floor((t0 - (*scan).enter) / step - INTERVAL_GUARD)), 0);
    let end = min(i32(floor((t1 - (*scan).enter) / step + INTERVAL_GUARD)) + 1, samples);
    for (var k = max(first, i32((*scan).next)); k < end; k++) {
        let t_a = (*scan).enter + f32(k) * step;
        if t_a >= (*scan).limit {
            (*scan).done = true;
            return;
        }
        let t_b = (*scan).enter + f32(k + 1) * step;
        if !CERTIFIED || may_vanish(scan, t_a, t_b) {
            var f_a: f32;
            if (*scan).last_k == u32(k) {
                f_a = (*scan).last_f;
            } else {
                f_a = value_at(scan, t_a);
            }
            let f_b = value_at(scan, t_b);
            (*scan).last_k = u32(k + 1);
            (*scan).last_f = f_b;
            let a = vec2<f32>(t_a, f_a);
            let b = vec2<f32>(t_b, f_b);
            let tolerance = root_tolerance(t_a);
            var root = NO_ROOT;
            if CERTIFIED {
                root = certified_root(scan, a, b, tolerance);
            } else if sign_change(f_a, f_b) {
                root = refine(scan, a, b, tolerance);
            }
            if root != NO_ROOT {
                (*scan).done = true;
                if root < (*scan).limit {
                    (*scan).root = root;
                }
                return;
            }
        }
        (*scan).next = u32(k + 1);
    }
}

// Cell `index` of `cells`: (index of its first kept child, mask of its
// kept children, index of its parent).
fn first_child(index: u32) -> u32 {
    return cells[3u * index];
}

fn child_mask(index: u32) -> u32 {
    return cells[3u * index + 1u];
}

fn parent(index: u32) -> u32 {
    return cells[3u * index + 2u];
}

// The child mask reordered so that bit i is child i ^ dir_mask: the
// crossing order. Each set bit of dir_mask swaps blocks of that size.
fn crossing_order(mask: u32, dir_mask: u32) -> u32 {
    var m = mask;
    m = select(m, ((m & 0x5555u) << 1u) | ((m >> 1u) & 0x5555u), (dir_mask & 1u) != 0u);
    m = select(m, ((m & 0x3333u) << 2u) | ((m >> 2u) & 0x3333u), (dir_mask & 2u) != 0u);
    m = select(m, ((m & 0x0f0fu) << 4u) | ((m >> 4u) & 0x0f0fu), (dir_mask & 4u) != 0u);
    m = select(m, ((m & 0x00ffu) << 8u) | ((m >> 8u) & 0x00ffu), (dir_mask & 8u) != 0u);
    return m;
}

// The traversal's stack: the crossing-order position (4 bits) of the child
// entered at each level, levels 0-7 in x and 8-15 in y.
fn entered_at(entered: vec2<u32>, level: u32) -> u32 {
    return (select(entered.x, entered.y, level >= 8u) >> (4u * (level % 8u))) & 15u;
}

fn with_entered(entered: vec2<u32>, level: u32, position: u32) -> vec2<u32> {
    let shift = 4u * (level % 8u);
    let word = select(entered.x, entered.y, level >= 8u);
    let updated = (word & ~(15u << shift)) | (position << shift);
    return select(vec2<u32>(updated, entered.y), vec2<u32>(entered.x, updated), level >= 8u);
}

// A cell as one ray sees it: the ray parameters where it meets the cell's
// lower, middle and upper planes, the t-range inside the cell, and the
// children worth a slab test.
struct CellView {
    at_lo: vec4<f32>,
    at_mid: vec4<f32>,
    at_hi: vec4<f32>,
    range: vec2<f32>,
    // The kept children in halves of the cell that the ray's range meets
    // (src/render/cpu.rs drops the others the same way), in crossing
    // order: bit i is child i ^ dir_mask.
    candidates: u32,
}

// The t-range inside the box between two planes' parameters per axis.
fn slab_range(ray: Slabs, a: vec4<f32>, b: vec4<f32>) -> vec2<f32> {
    let near = select(min(a, b), vec4<f32>(-FAR), ray.parallel);
    let far = select(max(a, b), vec4<f32>(FAR), ray.parallel);
    let t0 = max(max(max(near.x, near.y), max(near.z, near.w)), 0.0);
    let t1 = min(min(far.x, far.y), min(far.z, far.w));
    return vec2<f32>(t0, t1);
}

// The cell at integer coordinates `coords` of a level whose cells have
// sides `side`, with child mask `mask`, for a ray inside it. Along an axis
// the ray is parallel to, it is in one half: the upper one iff it is above
// the middle plane (a ray in that plane counts as just below it).
fn view_cell(ray: Slabs, corner: vec4<f32>, side: vec4<f32>, coords: vec4<u32>, mask: u32,
             dir_mask: u32) -> CellView {
    let lo = corner + vec4<f32>(coords) * side;
    let hi = corner + vec4<f32>(coords + vec4<u32>(1u)) * side;
    let mid = 0.5 * (lo + hi);
    let at_lo = (lo - ray.origin) * ray.inverse;
    let at_mid = (mid - ray.origin) * ray.inverse;
    let at_hi = (hi - ray.origin) * ray.inverse;
    let range = slab_range(ray, at_lo, at_hi);
    let above = ray.origin > mid;
    let lower = select((max(at_lo, at_mid) >= vec4<f32>(range.x)) & (min(at_lo, at_mid) <= vec4<f32>(range.y)),
                       !above, ray.parallel);
    let upper = select((max(at_mid, at_hi) >= vec4<f32>(range.x)) & (min(at_mid, at_hi) <= vec4<f32>(range.y)),
                       above, ray.parallel);
    var halves = select(0u, 0x5555u, lower.x) | select(0u, 0xaaaau, upper.x);
    halves &= select(0u, 0x3333u, lower.y) | select(0u, 0xccccu, upper.y);
    halves &= select(0u, 0x0f0fu, lower.z) | select(0u, 0xf0f0u, upper.z);
    halves &= select(0u, 0x00ffu, lower.w) | select(0u, 0xff00u, upper.w);
    return CellView(at_lo, at_mid, at_hi, range, crossing_order(mask & halves, dir_mask));
}

// The first root of surface `index` along `ray` (its own coordinates)
// before `limit`, or NO_ROOT; the ray is that of pixel (x, y) of the
// dispatch's tile.
//
// After the tile pass, the ray searches its screen tile's live segments;
// else
// the tree is walked front to back: a cell's children are tried in the
// order c = i ^ dir_mask, i = 0, 1, ..., which for halved cells is the
// order the ray crosses them, so the first sign change found is the first
// along the ray (src/render/cpu.rs walks the same order). The walk keeps
// no arrays, which a SIMD driver such as lavapipe would gather from: the
// current cell's integer coordinates give its box, the cells store their
// parents, and the stack is 4 bits a level.
fn first_root(index: u32, ray: Ray, limit: f32, x: u32, y: u32) -> f32 {
    let surface = surfaces[index];
    let slabs = slabs(ray);
    let span = ray_box(slabs, surface.domain_lo, surface.domain_hi);
    if span.x > span.y || span.x >= limit {
        return NO_ROOT;
    }
    var scan = Scan(index, ray, span.x, (span.y - span.x) / f32(frame.samples), limit,
                    0u, NO_SURFACE, 0.0, false, NO_ROOT);
    if !(scan.step > 0.0) {
        return NO_ROOT;
    }
    if frame.screen_tiles == 1u {
        scan_live(&scan, live[live_index(x, y, index)]);
        return scan.root;
    }
    if surface.tree_depth == 0u {
        scan_leaf(&scan, span.x, span.y);
        return scan.root;
    }
    let dir_mask = select(0u, 1u, ray.dir.x < 0.0) | select(0u, 2u, ray.dir.y < 0.0)
        | select(0u, 4u, ray.dir.z < 0.0) | select(0u, 8u, ray.dir.w < 0.0);
    let corner = surface.domain_lo;
    var side = surface.domain_hi - surface.domain_lo;
    var level = 0u;
    var cell = surface.root_cell;
    var coords = vec4<u32>(0u);
    var view = view_cell(slabs, corner, side, coords, child_mask(cell), dir_mask);
    var entered = vec2<u32>(0u);
    var next = 0u;
    // One cell view per iteration at most, made after the branches: SIMD
    // lanes that ascend and lanes that descend then share it.
    loop {
        let remaining = view.candidates & (0xffffu << next);
        var moved = false;
        if remaining == 0u {
            if level == 0u {
                break;
            }
            level -= 1u;
            cell = parent(cell);
            coords = coords >> vec4<u32>(1u);
            side *= 2.0;
            next = entered_at(entered, level) + 1u;
            moved = true;
        } else {
            let position = countTrailingZeros(remaining);
            next = position + 1u;
            let c = position ^ dir_mask;
            let upper = (vec4<u32>(c) & vec4<u32>(1u, 2u, 4u, 8u)) != vec4<u32>(0u);
            let range = slab_range(slabs, select(view.at_lo, view.at_mid, upper),
                                   select(view.at_mid, view.at_hi, upper));
            if range.x <= range.y {
                if range.x >= limit {
                    return NO_ROOT;
                }
                if level + 1u == surface.tree_depth {
                    scan_leaf(&scan, range.x, range.y);
                    if scan.done {
                        return scan.root;
                    }
                } else {
                    entered = with_entered(entered, level, position);
                    level += 1u;
                    let mask = child_mask(cell);
                    cell = first_child(cell) + countOneBits(mask & ((1u << c) - 1u));
                    coords = 2u * coords + select(vec4<u32>(0u), vec4<u32>(1u), upper);
                    side *= 0.5;
                    next = 0u;
                    moved = true;
                }
            }
        }
        if moved {
            view = view_cell(slabs, corner, side, coords, child_mask(cell), dir_mask);
        }
    }
    return NO_ROOT;
}

// Phong in R^4 (docs/method.md section 6) at world point p, normal n facing
// the ray.
fn shade(surface: Surface, p: vec4<f32>, n: vec4<f32>, dir: vec4<f32>) -> vec3<f32> {
    let eye = -dir;
    var color = surface.phong.x * surface.ambient.rgb * frame.ambient.rgb;
    for (var k = 0u; k < frame.light_count; k++) {
        let light = lights[k];
        var l: vec4<f32>;
        if light.color.w == 1.0 {
            l = normalize(light.vector - p);
        } else {
            l = normalize(-light.vector);
        }
        let n_dot_l = dot(n, l);
        let diffuse = surface.phong.y * max(n_dot_l, 0.0) * surface.diffuse.rgb;
        var specular = vec3<f32>(0.0);
        if n_dot_l > 0.0 {
            let reflected = 2.0 * n_dot_l * n - l;
            let r_dot_e = max(dot(reflected, eye), 0.0);
            var gloss = select(0.0, 1.0, surface.phong.w == 0.0);
            if r_dot_e > 0.0 {
                gloss = pow(r_dot_e, surface.phong.w);
            }
            specular = surface.phong.z * gloss * surface.specular.rgb;
        }
        color += (diffuse + specular) * light.color.rgb;
    }
    return color;
}

// The silhouette and boundary highlights (src/render/mod.rs, `highlight`).
fn highlight(shaded: vec3<f32>, n_dot_dir: f32, boundary_distance: f32, band: f32) -> vec3<f32> {
    var color = shaded;
    if frame.silhouette.w == 1.0 {
        let weight = clamp(1.0 - abs(n_dot_dir) / SILHOUETTE_COS, 0.0, 1.0);
        color = mix(color, frame.silhouette.rgb, weight * weight * (3.0 - 2.0 * weight));
    }
    if frame.boundary.w == 1.0 {
        let weight = clamp(1.0 - boundary_distance / band, 0.0, 1.0);
        color = mix(color, frame.boundary.rgb, weight);
    }
    return color;
}

// View::root_tolerance.
fn root_tolerance(t: f32) -> f32 {
    return min(ROOT_TOLERANCE * pixel_footprint(t), ROOT_TOLERANCE_RELATIVE * max(t, 1.0));
}

fn pixel_footprint(depth: f32) -> f32 {
    let per_unit = 2.0 * frame.half_height / f32(frame.size.y / frame.layers);
    return select(per_unit * depth, per_unit, frame.orthographic == 1u);
}

fn to_local(ray: Ray, rotate: mat4x4<f32>) -> Ray {
    // v * m is transpose(m) * v: the inverse rotation.
    return Ray(ray.origin * rotate, ray.dir * rotate);
}

// The colour and depth of pixel (x, y) of the dispatch's tile.
fn trace_pixel(x: u32, y: u32) -> vec4<f32> {
    let ray = camera_ray(tile.origin.x + x, tile.origin.y + y);
    var best_t = FAR;
    var best = NO_SURFACE;
    for (var index = 0u; index < SURFACE_COUNT; index++) {
        let t = first_root(index, to_local(ray, surfaces[index].rotate), best_t, x, y);
        if t != NO_ROOT {
            best_t = t;
            best = index;
        }
    }
    if best == NO_SURFACE {
        return vec4<f32>(frame.background.rgb, -1.0);
    }
    let surface = surfaces[best];
    let local = to_local(ray, surface.rotate);
    let local_point = local.origin + best_t * local.dir;
    let g = surface.rotate * field_gradient(best, local_point);
    let length_g = length(g);
    var n = -ray.dir;
    // No normal (a ridge, or 0 not a regular value): face the viewer.
    if length_g > 0.0 && length_g < FAR {
        n = g / length_g;
    }
    if dot(n, ray.dir) > 0.0 {
        n = -n;
    }
    let p = ray.origin + best_t * ray.dir;
    let shaded = shade(surface, p, n, ray.dir);
    let to_boundary = max(min(local_point - surface.domain_lo, surface.domain_hi - local_point),
                          vec4<f32>(0.0));
    let distance = min(min(to_boundary.x, to_boundary.y), min(to_boundary.z, to_boundary.w));
    let band = BOUNDARY_PIXELS * pixel_footprint(best_t);
    return vec4<f32>(highlight(shaded, dot(n, ray.dir), distance, band), best_t);
}

// An 8 x 8 block of pixels per workgroup, numbered so that each run of 8
// invocations (one SIMD batch on an 8-wide CPU driver, a quarter of a warp)
// is a 4 x 2 block: nearby rays walk nearly the same cells.
@compute @workgroup_size(64)
fn main(@builtin(workgroup_id) group: vec3<u32>, @builtin(local_invocation_index) l: u32) {
    let x = group.x * 8u + ((l & 3u) | ((l >> 1u) & 4u));
    let y = group.y * 8u + (((l >> 2u) & 1u) | ((l >> 3u) & 6u));
    if x >= tile.size.x || y >= tile.size.y {
        return;
    }
    pixels[y * tile.size.x + x] = trace_pixel(x, y);
}
