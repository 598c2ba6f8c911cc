// The bubble tracer. Twin of runtime/src/trace.rs, crossing.rs, bvh.rs and camera.rs, function
// for function (runtime/MODEL.md lists every pair and the test that holds it). A bubble is a thin
// spherical shell: at every film crossing it reflects R times the radiance from the mirror
// direction and passes (1 - R) straight on, unbent.
//
// A frame is two dispatches over 8x8 pixel tiles (runtime/src/tiles.rs): `background` for the
// tiles no bubble covers (the environment only) and `bubbles_covered` for the rest. Software
// adapters run both sides of a branch for every lane, so a cheap pixel must not share a dispatch
// with the film code; choices that hold for a whole run are pipeline constants, so unused code is
// compiled out.

// `FilmMethod::code`: how a film is coloured. The Rust test `layout::tests::shader_codes_match_the_rust_enums`
// keeps these equal to the enums' codes.
const FILM_LUT: u32 = 0u;
// A list of wavelength samples: the spectral sums and rgb3.
const FILM_SPECTRAL: u32 = 1u;
const FILM_CONSTANT: u32 = 2u;
const FILM_BELCOUR: u32 = 3u;
override FILM_METHOD: u32 = FILM_LUT;
// `Aov::code`: what `params.aov` asks a pixel to hold.
const AOV_BEAUTY: u32 = 0u;
const AOV_THICKNESS: u32 = 1u;
const AOV_REFLECTANCE: u32 = 2u;
// Whether a reflected ray can meet another bubble (false: only the shell it leaves).
override REFLECTION_TESTS: bool = true;
// Output words per pixel: 2 (RGBA half) or 4 (RGBA f32).
override OUTPUT_WORDS: u32 = 2u;
// `Transport`: s and p carried apart (false: their mean at every crossing), and how many times a
// reflected ray is reflected again at the first film it meets (runtime/MODEL.md Eq. M4); the
// defaults are `Transport::DEFAULT`'s.
override POLARISED: bool = true;
// With POLARISED, whether the diagonal linear polarisation (w_U) that a turn of the plane of
// incidence between bubbles gives is carried to the next film (runtime/MODEL.md Eq. M2).
override DIAGONAL: bool = true;
override REFLECTED_BOUNCES: u32 = 2u;
// Whether what is left inside a bubble after the last bounce leaves along the rest of its chord
// series (runtime/MODEL.md Eq. M5) rather than whole in its last direction.
override CHORD_REST: bool = true;
// Whether the films that light passed at a followed bounce crosses on its way on reflect into
// followed rays (runtime/MODEL.md Eq. M6) rather than the environment only.
override ONWARD_REFLECTIONS: bool = true;

struct Params {
    origin: vec3<f32>,
    tan_half_fov_y: f32,
    forward: vec3<f32>,
    aspect: f32,
    right: vec3<f32>,
    pixel_angle: f32,
    up: vec3<f32>,
    time: f32,
    width: u32,
    height: u32,
    samples: u32,
    aov: u32,
    node_count: u32,
    env_max_level: f32,
    env_scale: f32,
    env_texel_angle: f32,
    env_rotation: vec2<f32>,
    tiles_x: u32,
    spectral_count: u32,
    lut_size: vec2<u32>,
    lut_axes: vec2<u32>,
    lut_thickness_nm: vec2<f32>,
    lut_cos: vec2<f32>,
    env_first_level: f32,
    pad0: u32,
    lut_band_size: vec2<u32>,
    band_thickness_nm: vec2<f32>,
    pad1: vec2<u32>,
    // m_b of runtime/MODEL.md Eq. M8, one column a band.
    band_colours: mat4x3<f32>,
}

struct Bubble {
    center: vec3<f32>,
    radius: f32,
    thickness_min_nm: f32,
    thickness_max_nm: f32,
    noise_scale: f32,
    noise_octaves: u32,
    noise_speed: f32,
    drainage: f32,
    seed: f32,
    film_layer: u32,
    film_ior: f32,
    pad0: f32,
    pad1: f32,
    pad2: f32,
}

// Twin of `layout::BvhNode`: a box; a leaf holds one bubble. Nodes are in depth-first order, and `skip`
// is the node after this one's subtree.
struct BvhNode {
    lo: vec3<f32>,
    skip: u32,
    hi: vec3<f32>,
    bubble: u32,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> bubbles: array<Bubble>;
@group(0) @binding(2) var env_texture: texture_2d<f32>;
@group(0) @binding(3) var env_sampler: sampler;
@group(0) @binding(4) var lut_texture: texture_2d_array<u32>;
@group(0) @binding(5) var<storage, read> spectral_samples: array<SpectralSample>;
@group(0) @binding(6) var<storage, read_write> output: array<u32>;
@group(0) @binding(7) var<storage, read> tiles: array<u32>;
@group(0) @binding(8) var<storage, read> nodes: array<BvhNode>;
@group(0) @binding(9) var lut_band_texture: texture_2d_array<u32>;

const MAX_CROSSINGS: u32 = 32u;
// Twin of `layout::NO_BUBBLE`.
const NO_BUBBLE: u32 = 0xffffffffu;

// Twin of `View::ray`.
fn primary_ray(x: u32, y: u32, offset: vec2<f32>) -> vec3<f32> {
    let sx = ((f32(x) + offset.x) / f32(params.width) * 2.0 - 1.0) * params.aspect * params.tan_half_fov_y;
    let sy = (1.0 - (f32(y) + offset.y) / f32(params.height) * 2.0) * params.tan_half_fov_y;
    return normalize(params.forward + params.right * sx + params.up * sy);
}

// Twin of `sample_offset`: the R2 sequence, starting at the pixel centre.
fn sample_offset(s: u32) -> vec2<f32> {
    return fract(vec2<f32>(0.5) + f32(s) * vec2<f32>(0.7548777, 0.5698403));
}

struct Crossing {
    t: f32,
    bubble: u32,
    found: bool,
}

// Twin of `shell_crossing` (Haines et al. 2019, see there): where the ray (unit `dir`) meets
// bubble `b`'s shell beyond `t_min` (negative: never).
fn shell_crossing(b: Bubble, origin: vec3<f32>, dir: vec3<f32>, t_min: f32) -> f32 {
    let r = shell_roots(b, origin, dir);
    return select(select(-1.0, r.y, r.y > t_min), r.x, r.x > t_min);
}

// Twin of `shell_roots`: both t at which the ray's line meets the shell, nearer first (both
// negative where it misses).
fn shell_roots(b: Bubble, origin: vec3<f32>, dir: vec3<f32>) -> vec2<f32> {
    let oc = origin - b.center;
    let half_b = dot(oc, dir);
    let closest = oc - dir * half_b;
    let disc = b.radius * b.radius - dot(closest, closest);
    if disc < 0.0 {
        return vec2<f32>(-1.0);
    }
    let far = -half_b - select(sqrt(disc), -sqrt(disc), half_b < 0.0);
    if far == 0.0 {
        return vec2<f32>(-1.0);
    }
    let near = (dot(oc, oc) - b.radius * b.radius) / far;
    return vec2<f32>(min(near, far), max(near, far));
}

// Twin of `bvh::Crossings`: the nearest crossing and whether the ray meets a film beyond it.
struct Crossings {
    first: Crossing,
    beyond: bool,
}

// Twin of `Bvh::next_crossings`: the nearest crossing beyond `t_min` and whether there is one
// beyond it, walking the boxes the ray meets before the second-nearest crossing found so far.
fn next_crossings(origin: vec3<f32>, dir: vec3<f32>, t_min: f32) -> Crossings {
    var first = Crossing(3.4e38, 0u, false);
    var second = 3.4e38;
    let inv_dir = 1.0 / select(dir, vec3<f32>(1e-20), abs(dir) < vec3<f32>(1e-20));
    var i = 0u;
    while i < params.node_count {
        let node = nodes[i];
        let t_lo = (node.lo - origin) * inv_dir;
        let t_hi = (node.hi - origin) * inv_dir;
        let t_near = max(max(min(t_lo.x, t_hi.x), min(t_lo.y, t_hi.y)), min(t_lo.z, t_hi.z));
        let t_far = min(min(max(t_lo.x, t_hi.x), max(t_lo.y, t_hi.y)), max(t_lo.z, t_hi.z));
        let enters = t_near <= t_far && t_far > t_min && t_near < second;
        if enters && node.bubble != NO_BUBBLE {
            let roots = shell_roots(bubbles[node.bubble], origin, dir);
            for (var k = 0u; k < 2u; k++) {
                let t = roots[k];
                if t > t_min && t < first.t {
                    second = first.t;
                    first = Crossing(t, node.bubble, true);
                } else if t > t_min && t < second {
                    second = t;
                }
            }
        }
        i = select(node.skip, i + 1u, enters);
    }
    return Crossings(first, second < 3.4e38);
}

// Twin of `Tracer::env` (and of the level clamp in `EnvMap::sample`): levels are numbered as in
// the full pyramid, of which the texture holds `env_first_level` on.
fn env_lookup(dir: vec3<f32>, spread: f32) -> vec3<f32> {
    let level = log2(max(spread, 1e-8) / params.env_texel_angle);
    let held = clamp(level, params.env_first_level, params.env_max_level) - params.env_first_level;
    return env_sample(env_texture, env_sampler, dir, held, params.env_rotation, params.env_scale);
}

// Twin of `film::CONSTANT_REFLECTANCE`.
const FILM_CONSTANT_REFLECTANCE: f32 = 0.04;

// A film's reflectance of s and of p light, RGB each; twin of `Polarised<Vec3>`.
struct FilmReflectance {
    s: vec3<f32>,
    p: vec3<f32>,
}

// Twin of `FilmShading::reflectance`, by `FILM_METHOD`.
fn film_reflectance(b: Bubble, d_nm: f32, cos_theta: f32) -> FilmReflectance {
    if FILM_METHOD == FILM_SPECTRAL {
        return film_spectral(d_nm, cos_theta, b.film_ior);
    } else if FILM_METHOD == FILM_CONSTANT {
        return FilmReflectance(vec3<f32>(FILM_CONSTANT_REFLECTANCE), vec3<f32>(FILM_CONSTANT_REFLECTANCE));
    } else if FILM_METHOD == FILM_BELCOUR {
        let rgb = film_belcour(d_nm, cos_theta, b.film_ior);
        return FilmReflectance(rgb, rgb);
    }
    return lut_sample(b.film_layer, b.film_ior, d_nm, cos_theta);
}

// Twin of `polarisation::Weight`: how much the camera sees of s and of p light arriving along a
// ray, and of its diagonal linear polarisation, in the frame whose s axis is `s_axis` (zero: none
// yet).
struct Weight {
    s: vec3<f32>,
    p: vec3<f32>,
    u: vec3<f32>,
    s_axis: vec3<f32>,
    bands: Bands,
}

// Twin of `Weight::DETECTOR`.
fn detector_weight() -> Weight {
    return Weight(vec3<f32>(1.0), vec3<f32>(1.0), vec3<f32>(0.0), vec3<f32>(0.0), bands_none());
}

// Twin of `Weight::turned` (Eq. M2): (w_Q, w_U) turned by 2 phi, for light travelling along -dir.
fn weight_turned(w: Weight, s_axis: vec3<f32>, dir: vec3<f32>, diagonal: bool) -> Weight {
    if all(s_axis == vec3<f32>(0.0)) {
        return w;
    }
    let cos_phi = dot(w.s_axis, s_axis);
    let sin_phi = dot(w.s_axis, cross(s_axis, dir));
    let cos_2phi = cos_phi * cos_phi - sin_phi * sin_phi;
    let sin_2phi = 2.0 * cos_phi * sin_phi;
    let i = 0.5 * (w.s + w.p);
    let q0 = 0.5 * (w.s - w.p);
    let q = q0 * cos_2phi - w.u * sin_2phi;
    let u = select(vec3<f32>(0.0), q0 * sin_2phi + w.u * cos_2phi, diagonal);
    var bands = w.bands;
    if SPECTRAL_BANDS {
        bands = bands_turned(w.bands, cos_2phi);
    }
    return Weight(i + q, i - q, u, s_axis, bands);
}

// Twin of `polarisation::Diattenuation`: what a crossing passes of s, of p and of w_U.
struct Diattenuation {
    s: vec3<f32>,
    p: vec3<f32>,
    x: vec3<f32>,
    bands: Bands,
}

// Twin of `Weight::times`.
fn weight_times(w: Weight, f: Diattenuation) -> Weight {
    var bands = w.bands;
    if SPECTRAL_BANDS {
        bands = bands_times(w.bands, f.bands);
    }
    return Weight(w.s * f.s, w.p * f.p, w.u * f.x, w.s_axis, bands);
}

// Twin of `polarisation::diagonal_sign`: the sign of a film's r_s conj(r_p) with no retardance,
// -1 nearer normal incidence than Brewster's angle, +1 beyond.
fn diagonal_sign(cos_theta: f32, film_ior: f32) -> f32 {
    return select(1.0, -1.0, cos_theta * cos_theta * (1.0 + film_ior * film_ior) > 1.0);
}

// Twin of `Weight::filters`: the weights, corrected by the bands where they are carried (Eq. M9).
fn weight_filters(w: Weight) -> FilmReflectance {
    if SPECTRAL_BANDS {
        return FilmReflectance(w.s + bands_correction_s(w.bands), w.p + bands_correction_p(w.bands));
    }
    return FilmReflectance(w.s, w.p);
}

// Twin of `Weight::of` (Eq. M3).
fn weight_of(w: Weight, l: vec3<f32>) -> vec3<f32> {
    var f = 0.5 * (w.s + w.p);
    if SPECTRAL_BANDS {
        f += bands_correction_mean(w.bands);
    }
    return f * l;
}

// Twin of `S_AXIS_MIN`.
const S_AXIS_MIN: f32 = 1e-6;

struct Shaded {
    point: vec3<f32>,
    dir: vec3<f32>,
    reflected: vec3<f32>,
    thickness_nm: f32,
    reflectance: FilmReflectance,
    s_axis: vec3<f32>,
    diagonal_sign: f32,
    spread_gain: f32,
    band_means: BandMeans,
}

// Twin of `Tracer::shade`.
fn shade_crossing(origin: vec3<f32>, dir: vec3<f32>, hit: Crossing, footprint: f32) -> Shaded {
    let b = bubbles[hit.bubble];
    let point = origin + dir * hit.t;
    let normal = (point - b.center) / b.radius;
    let cos_theta = min(abs(dot(dir, normal)), 1.0);
    let film = NoiseFilm(b.thickness_min_nm, b.thickness_max_nm, b.noise_scale, b.noise_octaves,
        b.noise_speed, b.drainage, b.seed);
    var d_nm = 0.0;
    if FILM_METHOD != FILM_CONSTANT {
        d_nm = noise_thickness_nm(normal, film, params.time);
    }
    var reflectance = film_reflectance(b, d_nm, cos_theta);
    if !POLARISED {
        let mean = 0.5 * (reflectance.s + reflectance.p);
        reflectance = FilmReflectance(mean, mean);
    }
    let reflected = dir - normal * (2.0 * dot(dir, normal));
    let s_axis = cross(dir, normal);
    var unit_s_axis = vec3<f32>(0.0);
    if length(s_axis) > S_AXIS_MIN {
        unit_s_axis = normalize(s_axis);
    }
    var band_means = bands_none().means;
    if SPECTRAL_BANDS {
        band_means = band_sample(b.film_layer, d_nm, cos_theta);
    }
    return Shaded(point, dir, reflected, d_nm, reflectance, unit_s_axis, diagonal_sign(cos_theta, b.film_ior),
        2.0 * footprint / b.radius, band_means);
}

// Twin of `Shaded::capped`.
fn capped_reflectance(s: Shaded) -> FilmReflectance {
    return FilmReflectance(min(s.reflectance.s, vec3<f32>(1.0)), min(s.reflectance.p, vec3<f32>(1.0)));
}

struct Split {
    reflected: Weight,
    transmitted: Weight,
}

// Twin of `Shaded::split`: a channel's reflectance above 1 (near grazing incidence) is capped at 1,
// so that no crossing passes a negative share of it and a chord series R^k dies out.
fn split_weight(s: Shaded, w: Weight) -> Split {
    let turned = weight_turned(w, s.s_axis, s.dir, POLARISED && DIAGONAL);
    let r = capped_reflectance(s);
    let t = FilmReflectance(vec3<f32>(1.0) - r.s, vec3<f32>(1.0) - r.p);
    // Twin of `Diattenuation::reflected_and_passed`: x only where w_U is carried.
    var x_r = vec3<f32>(0.0);
    var x_t = vec3<f32>(0.0);
    if POLARISED && DIAGONAL {
        x_r = s.diagonal_sign * sqrt(max(r.s * r.p, vec3<f32>(0.0)));
        x_t = sqrt(max(t.s * t.p, vec3<f32>(0.0)));
    }
    var b_r = bands_none();
    var b_t = bands_none();
    if SPECTRAL_BANDS {
        b_r = bands_reflected(s.band_means);
        b_t = bands_passed(b_r);
    }
    return Split(weight_times(turned, Diattenuation(r.s, r.p, x_r, b_r)),
        weight_times(turned, Diattenuation(t.s, t.p, x_t, b_t)));
}

// Twin of `self_offset`.
fn self_offset(b: u32) -> f32 {
    return 1e-4 * bubbles[b].radius;
}

// Twin of `Tracer::reflected_crossings`.
fn reflected_crossings(origin: vec3<f32>, dir: vec3<f32>, t_min: f32, from_bubble: u32) -> Crossings {
    if REFLECTION_TESTS {
        return next_crossings(origin, dir, t_min);
    }
    let r = shell_roots(bubbles[from_bubble], origin, dir);
    if r.x > t_min {
        return Crossings(Crossing(r.x, from_bubble, true), true);
    }
    return Crossings(Crossing(r.y, from_bubble, r.y > t_min), false);
}

// Twin of `trace::ONWARD_RAYS`.
const ONWARD_RAYS: u32 = 4u;

// Twin of `trace::Ray`: a ray that leaves a film.
struct Ray {
    origin: vec3<f32>,
    dir: vec3<f32>,
    spread: f32,
    from_bubble: u32,
    w: Weight,
}

// Twin of `Onward` (Eq. M6): `count` rays waiting, `taken` of ONWARD_RAYS taken by this camera ray.
// One field a ray, ONWARD_RAYS of them (the test `layout::tests::the_onward_slots_are_onward_rays`
// counts them), pushed and popped by a switch: an array indexed at run time would be kept in
// memory, which on llvmpipe cost a tenth of the frame, even with no ray ever waiting.
struct Onward {
    ray_0: Ray,
    ray_1: Ray,
    ray_2: Ray,
    ray_3: Ray,
    count: u32,
    taken: u32,
}

// Twin of `onward.rays.push`.
fn onward_push(onward: ptr<function, Onward>, ray: Ray) {
    switch (*onward).count {
        case 0u: { (*onward).ray_0 = ray; }
        case 1u: { (*onward).ray_1 = ray; }
        case 2u: { (*onward).ray_2 = ray; }
        default: { (*onward).ray_3 = ray; }
    }
    (*onward).count += 1u;
}

// Twin of `onward.rays.pop`, for an `onward` that holds a ray.
fn onward_pop(onward: ptr<function, Onward>) -> Ray {
    (*onward).count -= 1u;
    switch (*onward).count {
        case 0u: { return (*onward).ray_0; }
        case 1u: { return (*onward).ray_1; }
        case 2u: { return (*onward).ray_2; }
        default: { return (*onward).ray_3; }
    }
}

// Twin of `Shaded::reflection`.
fn reflection(s: Shaded, bubble: u32, spread: f32, w: Weight) -> Ray {
    return Ray(s.point, s.reflected, spread + s.spread_gain, bubble, w);
}

// Twin of `trace::REFLECTED_CUT`.
const REFLECTED_CUT: f32 = 1e-3;

// Twin of `trace::ONWARD_CUT`.
const ONWARD_CUT: f32 = 1e-2;

fn max_element3(v: vec3<f32>) -> f32 {
    return max(max(v.x, v.y), v.z);
}

// Twin of `Weight::largest`.
fn weight_largest(w: Weight) -> f32 {
    return max(max_element3(abs(w.s)), max_element3(abs(w.p)));
}

// Twin of `Tracer::trace_reflected` (Eq. M4, M5): each bounce one walk along the ray, its first
// crossing the bounce and the rest those of the light the bounce passed, which reflect into
// `onward` or the environment. One place shades the crossings of both: a bounce and then a walk
// of its own beyond it, two copies of the crossing code, run slower on llvmpipe for the same
// crossings (runtime/MODEL.md, Eq. M4).
fn trace_reflected(ray: Ray, onward: ptr<function, Onward>) -> vec3<f32> {
    var origin = ray.origin;
    var dir = ray.dir;
    var spread = ray.spread;
    var from_bubble = ray.from_bubble;
    var w = ray.w;
    var radiance = vec3<f32>(0.0);
    // The rest (Eq. M5) takes the mean reflectance of the crossings followed in the bubble it
    // ends in.
    var sum = FilmReflectance(vec3<f32>(0.0), vec3<f32>(0.0));
    var band_sum = BandMeans(vec4<f32>(0.0), vec4<f32>(0.0));
    var bounces = 0.0;
    for (var k = 0u; k < REFLECTED_BOUNCES; k++) {
        if weight_largest(w) < REFLECTED_CUT {
            return radiance + weight_of(w, env_lookup(dir, spread));
        }
        var walk_origin = origin;
        var walk_from = from_bubble;
        var t_min = self_offset(from_bubble);
        var passed = w;
        var bounced = false;
        var next = ray;
        var seen_on = vec3<f32>(0.0);
        for (var i = 0u; i <= MAX_CROSSINGS; i++) {
            let crossings = reflected_crossings(walk_origin, dir, t_min, walk_from);
            let hit = crossings.first;
            if !hit.found {
                break;
            }
            let s = shade_crossing(walk_origin, dir, hit, spread * hit.t);
            let split = split_weight(s, passed);
            passed = split.transmitted;
            if bounced {
                // A film beyond the bounce, where the light it passed goes on.
                let reflected = reflection(s, hit.bubble, spread, split.reflected);
                if ONWARD_REFLECTIONS && (*onward).taken < ONWARD_RAYS && weight_largest(reflected.w) >= ONWARD_CUT {
                    onward_push(onward, reflected);
                    (*onward).taken += 1u;
                } else {
                    seen_on += weight_of(reflected.w, env_lookup(reflected.dir, reflected.spread));
                }
                t_min = hit.t;
                continue;
            }
            if hit.bubble != from_bubble {
                sum = FilmReflectance(vec3<f32>(0.0), vec3<f32>(0.0));
                band_sum = BandMeans(vec4<f32>(0.0), vec4<f32>(0.0));
                bounces = 0.0;
            }
            let r = capped_reflectance(s);
            sum = FilmReflectance(sum.s + r.s, sum.p + r.p);
            if SPECTRAL_BANDS {
                band_sum = BandMeans(band_sum.s + s.band_means.s, band_sum.p + s.band_means.p);
            }
            bounces += 1.0;
            bounced = true;
            next = reflection(s, hit.bubble, spread, split.reflected);
            if !crossings.beyond {
                // The passed light meets no film beyond the bounce: the walk ends here.
                break;
            }
            walk_origin = s.point;
            walk_from = hit.bubble;
            t_min = self_offset(hit.bubble);
        }
        if !bounced {
            return radiance + weight_of(w, env_lookup(dir, spread));
        }
        radiance += seen_on + weight_of(passed, env_lookup(dir, spread));
        origin = next.origin;
        dir = next.dir;
        spread = next.spread;
        from_bubble = next.from_bubble;
        w = next.w;
    }
    if CHORD_REST {
        let mean = FilmReflectance(sum.s / bounces, sum.p / bounces);
        let band_mean = BandMeans(band_sum.s / bounces, band_sum.p / bounces);
        return radiance + chord_rest(origin, dir, spread, from_bubble, mean, band_mean, w);
    }
    return radiance + weight_of(w, env_lookup(dir, spread));
}

// Twin of `trace::CHORD_EXITS`.
const CHORD_EXITS: u32 = 16u;

struct ChordMean {
    dir: vec3<f32>,
    spread: f32,
}

// Twin of `chord_mean` (Eq. M5).
fn chord_mean(dir: vec3<f32>, across: vec3<f32>, cos_alpha: f32, sin_alpha: f32, rho: f32, spread: f32) -> ChordMean {
    let den = vec2<f32>(1.0 - rho * cos_alpha, -rho * sin_alpha);
    let scale = (1.0 - rho) / dot(den, den);
    let mean = dir * (den.x * scale) + across * (-den.y * scale);
    let len = length(mean);
    let deviation = sqrt(max(2.0 * (1.0 - len), 0.0));
    return ChordMean(select(dir, mean / len, len > 0.0), spread + deviation);
}

// Twin of `Tracer::chord_rest` (Eq. M5).
fn chord_rest(origin: vec3<f32>, dir: vec3<f32>, start_spread: f32, b: u32, r: FilmReflectance, r_bands: BandMeans,
    weight: Weight) -> vec3<f32> {
    let bubble = bubbles[b];
    let offset = self_offset(b);
    let t = shell_crossing(bubble, origin, dir, offset);
    if t <= offset {
        return weight_of(weight, env_lookup(dir, start_spread));
    }
    let normal = (origin + dir * t - bubble.center) / bubble.radius;
    let next = dir - normal * (2.0 * dot(dir, normal));
    let cos_alpha = dot(dir, next);
    let side = next - dir * cos_alpha;
    let sin_alpha = length(side);
    let across = select(vec3<f32>(0.0), side / sin_alpha, sin_alpha > 0.0);
    let widening = 1.0 + 2.0 * t / bubble.radius;
    var exit = dir;
    var turn = vec2<f32>(1.0, 0.0);
    var spread = start_spread;
    var w = weight;
    var radiance = vec3<f32>(0.0);
    // The exits reach the environment alone, which reads no w_U (Eq. M3): it is not carried.
    var b_r = bands_none();
    var b_t = bands_none();
    if SPECTRAL_BANDS {
        b_r = bands_reflected(r_bands);
        b_t = bands_passed(b_r);
    }
    let rest_passed = Diattenuation(vec3<f32>(1.0) - r.s, vec3<f32>(1.0) - r.p, vec3<f32>(0.0), b_t);
    let rest_reflected = Diattenuation(r.s, r.p, vec3<f32>(0.0), b_r);
    for (var k = 0u; k < CHORD_EXITS; k++) {
        if weight_largest(w) < REFLECTED_CUT {
            return radiance + weight_of(w, env_lookup(exit, spread));
        }
        let passed = weight_times(w, rest_passed);
        radiance += weight_of(passed, env_lookup(exit, spread));
        w = weight_times(w, rest_reflected);
        turn = vec2<f32>(turn.x * cos_alpha - turn.y * sin_alpha, turn.x * sin_alpha + turn.y * cos_alpha);
        exit = dir * turn.x + across * turn.y;
        spread *= widening;
    }
    let across_k = across * turn.x - dir * turn.y;
    let mean_s = chord_mean(exit, across_k, cos_alpha, sin_alpha, (r.s.x + r.s.y + r.s.z) / 3.0, spread);
    let mean_p = chord_mean(exit, across_k, cos_alpha, sin_alpha, (r.p.x + r.p.y + r.p.z) / 3.0, spread);
    let f = weight_filters(w);
    return radiance + 0.5 * (f.s * env_lookup(mean_s.dir, mean_s.spread) + f.p * env_lookup(mean_p.dir, mean_p.spread));
}

struct Primary {
    radiance: vec3<f32>,
    thickness_nm: f32,
    reflectance: vec3<f32>,
}

// Twin of `Tracer::trace_primary`.
fn trace_primary(dir: vec3<f32>) -> Primary {
    let origin = params.origin;
    let spread = params.pixel_angle;
    var radiance = vec3<f32>(0.0);
    var w = detector_weight();
    var first = Primary(vec3<f32>(0.0), 0.0, vec3<f32>(0.0));
    var have_first = false;
    var onward: Onward;
    var t_min = 0.0;
    for (var i = 0u; i < MAX_CROSSINGS; i++) {
        let crossings = next_crossings(origin, dir, t_min);
        let hit = crossings.first;
        if !hit.found {
            break;
        }
        let s = shade_crossing(origin, dir, hit, spread * hit.t);
        if !have_first {
            first = Primary(vec3<f32>(0.0), s.thickness_nm, 0.5 * (s.reflectance.s + s.reflectance.p));
            have_first = true;
        }
        let split = split_weight(s, w);
        // The reflection, then the rays it left in `onward` (a camera ray takes at most
        // ONWARD_RAYS, so the loop empties the list). One call, so that the tracer is compiled
        // once; without the pipeline constant the loop runs once and no code reads the list.
        var ray = reflection(s, hit.bubble, spread, split.reflected);
        for (var k = 0u; k <= select(0u, ONWARD_RAYS, ONWARD_REFLECTIONS); k++) {
            radiance += trace_reflected(ray, &onward);
            if !ONWARD_REFLECTIONS || onward.count == 0u {
                break;
            }
            ray = onward_pop(&onward);
        }
        w = split.transmitted;
        t_min = hit.t;
        if !crossings.beyond {
            // No film beyond this one: the walk that would look for one is spared.
            break;
        }
    }
    radiance += weight_of(w, env_lookup(dir, spread));
    return Primary(radiance, first.thickness_nm, first.reflectance);
}

// Largest finite half float: the ceiling of a half output.
const HALF_MAX: f32 = 65504.0;

// Twin of `tiles::TILE`.
const TILE: u32 = 8u;

// The pixel this invocation draws: tile `tiles[k]` of its dispatch (k = workgroup index), or none.
fn tile_pixel(group: vec3<u32>, groups: vec3<u32>, local: vec3<u32>) -> vec3<u32> {
    let k = group.x + group.y * groups.x;
    if k >= arrayLength(&tiles) {
        return vec3<u32>(0u, 0u, 0u);
    }
    let tile = tiles[k];
    let pixel = vec2<u32>(tile % params.tiles_x, tile / params.tiles_x) * TILE + local.xy;
    return vec3<u32>(pixel, u32(pixel.x < params.width && pixel.y < params.height));
}

fn store(pixel: vec2<u32>, sum: vec3<f32>) {
    let value = sum / f32(params.samples);
    let i = (pixel.y * params.width + pixel.x) * OUTPUT_WORDS;
    if OUTPUT_WORDS == 2u {
        let v = clamp(value, vec3<f32>(-HALF_MAX), vec3<f32>(HALF_MAX));
        output[i] = pack2x16float(v.xy);
        output[i + 1u] = pack2x16float(vec2<f32>(v.z, 1.0));
    } else {
        output[i] = bitcast<u32>(value.x);
        output[i + 1u] = bitcast<u32>(value.y);
        output[i + 2u] = bitcast<u32>(value.z);
        output[i + 3u] = bitcast<u32>(1.0);
    }
}

// Twin of `Tracer::background`: a pixel whose rays all miss every bubble.
@compute @workgroup_size(8, 8)
fn background(@builtin(workgroup_id) group: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>,
    @builtin(local_invocation_id) local: vec3<u32>) {
    let pixel = tile_pixel(group, groups, local);
    if pixel.z == 0u {
        return;
    }
    var sum = vec3<f32>(0.0);
    if params.aov == AOV_BEAUTY {
        for (var s = 0u; s < params.samples; s++) {
            sum += env_lookup(primary_ray(pixel.x, pixel.y, sample_offset(s)), params.pixel_angle);
        }
    }
    store(pixel.xy, sum);
}

// Twin of `Tracer::pixel`.
@compute @workgroup_size(8, 8)
fn bubbles_covered(@builtin(workgroup_id) group: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>,
    @builtin(local_invocation_id) local: vec3<u32>) {
    let pixel = tile_pixel(group, groups, local);
    if pixel.z == 0u {
        return;
    }
    var sum = vec3<f32>(0.0);
    for (var s = 0u; s < params.samples; s++) {
        let p = trace_primary(primary_ray(pixel.x, pixel.y, sample_offset(s)));
        if params.aov == AOV_THICKNESS {
            sum += vec3<f32>(p.thickness_nm / 1000.0);
        } else if params.aov == AOV_REFLECTANCE {
            sum += p.reflectance;
        } else {
            sum += p.radiance;
        }
    }
    store(pixel.xy, sum);
}
