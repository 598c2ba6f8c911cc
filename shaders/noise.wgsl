// Film thickness over a bubble: gradient-noise fBm with a domain warp that flows with time, and
// gravity drainage. Twin of runtime/src/noise.rs: the same operations in the same order in f32,
// checked against each other by the test `shader_twins::noise_matches_the_cpu_twin`.

// The cell folding of Teschner et al. ("Optimized Spatial Hashing for Collision Detection of
// Deformable Objects", VMV 2003), with + for their xor so that the neighbours of a cell are one
// addition away.
const NOISE_FOLD = vec3<u32>(73856093u, 19349663u, 83492791u);

// Three random integers in [0, 1023] for a lattice cell, from the cell's folded index: 10 bits
// each of one 32-bit PCG output permutation (Jarzynski & Olano, "Hash Functions for GPU
// Rendering", JCGT 2020). Every film crossing hashes 48 cells, so the hash is kept to two
// multiplications.
fn noise_cell(folded: u32) -> vec3<f32> {
    let state = folded * 747796405u + 2891336453u;
    let h = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
    return vec3<f32>(vec3<u32>(h, h >> 11u, h >> 22u) & vec3<u32>(1023u));
}

// A cell's integers mapped to [-1, 1]: `NOISE_UNIT * n - 1`.
const NOISE_UNIT: f32 = 2.0 / 1023.0;

fn noise_fade(t: f32) -> f32 {
    return t * t * t * (t * (t * 6.0 - 15.0) + 10.0);
}

fn noise_lerp(a: f32, b: f32, t: f32) -> f32 {
    return a + (b - a) * t;
}

fn noise_lerp3(a: vec3<f32>, b: vec3<f32>, t: f32) -> vec3<f32> {
    return a + (b - a) * t;
}

// The lattice cell of p: its folded index, the position in it and the faded weights; twin of
// `lattice`.
struct NoiseLattice {
    c: u32,
    f: vec3<f32>,
    u: vec3<f32>,
}

fn noise_lattice(p: vec3<f32>) -> NoiseLattice {
    let cell = floor(p);
    let f = p - cell;
    let c = dot(bitcast<vec3<u32>>(vec3<i32>(cell)), NOISE_FOLD);
    return NoiseLattice(c, f, vec3<f32>(noise_fade(f.x), noise_fade(f.y), noise_fade(f.z)));
}

// Perlin gradient noise with a quintic fade, roughly in [-1, 1]. Each cell's gradient is
// `NOISE_UNIT * n - 1` for its integers n; the scale and the offset are applied once, after the
// interpolation: the interpolated offsets sum to (f - u) . (1, 1, 1).
fn noise_gradient_3d(p: vec3<f32>) -> f32 {
    let lattice = noise_lattice(p);
    let c = lattice.c;
    let f = lattice.f;
    let u = lattice.u;
    let k = NOISE_FOLD;
    let n000 = dot(noise_cell(c), f);
    let n100 = dot(noise_cell(c + k.x), f - vec3<f32>(1.0, 0.0, 0.0));
    let n010 = dot(noise_cell(c + k.y), f - vec3<f32>(0.0, 1.0, 0.0));
    let n110 = dot(noise_cell(c + k.x + k.y), f - vec3<f32>(1.0, 1.0, 0.0));
    let n001 = dot(noise_cell(c + k.z), f - vec3<f32>(0.0, 0.0, 1.0));
    let n101 = dot(noise_cell(c + k.x + k.z), f - vec3<f32>(1.0, 0.0, 1.0));
    let n011 = dot(noise_cell(c + k.y + k.z), f - vec3<f32>(0.0, 1.0, 1.0));
    let n111 = dot(noise_cell(c + k.x + k.y + k.z), f - vec3<f32>(1.0, 1.0, 1.0));
    let x00 = noise_lerp(n000, n100, u.x);
    let x10 = noise_lerp(n010, n110, u.x);
    let x01 = noise_lerp(n001, n101, u.x);
    let x11 = noise_lerp(n011, n111, u.x);
    let sum = noise_lerp(noise_lerp(x00, x10, u.y), noise_lerp(x01, x11, u.y), u.z);
    return NOISE_UNIT * sum - dot(f - u, vec3<f32>(1.0));
}

// Value noise of three channels, in [-1, 1]: each cell's three numbers, interpolated with the
// quintic fade. One lattice walk for a whole warp vector, a third of the cost of three gradient
// noises; a warp only displaces the fBm, so its own texture does not show.
fn noise_value_3d(p: vec3<f32>) -> vec3<f32> {
    let lattice = noise_lattice(p);
    let c = lattice.c;
    let u = lattice.u;
    let k = NOISE_FOLD;
    let x00 = noise_lerp3(noise_cell(c), noise_cell(c + k.x), u.x);
    let x10 = noise_lerp3(noise_cell(c + k.y), noise_cell(c + k.x + k.y), u.x);
    let x01 = noise_lerp3(noise_cell(c + k.z), noise_cell(c + k.x + k.z), u.x);
    let x11 = noise_lerp3(noise_cell(c + k.y + k.z), noise_cell(c + k.x + k.y + k.z), u.x);
    let sum = noise_lerp3(noise_lerp3(x00, x10, u.y), noise_lerp3(x01, x11, u.y), u.z);
    return NOISE_UNIT * sum - 1.0;
}

// Fractal sum, lacunarity 2 and gain 1/2, normalised by the sum of the amplitudes.
fn noise_fbm(p: vec3<f32>, octaves: u32) -> f32 {
    var sum = 0.0;
    var amplitude = 1.0;
    var total = 0.0;
    var q = p;
    for (var i = 0u; i < octaves; i++) {
        sum += amplitude * noise_gradient_3d(q);
        total += amplitude;
        amplitude *= 0.5;
        q = q * 2.0 + vec3<f32>(17.0, 31.0, 47.0);
    }
    return sum / total;
}

struct NoiseFilm {
    thickness_min_nm: f32,
    thickness_max_nm: f32,
    scale: f32,
    octaves: u32,
    speed: f32,
    drainage: f32,
    seed: f32,
}

// How far the warp displaces the fBm, in lattice cells: value noise has an RMS of 0.40, so this
// is an RMS displacement of 0.28 cells.
const NOISE_WARP: f32 = 0.7;

// Seconds over which drainage thins a film by a factor e at full strength.
const NOISE_DRAIN_SECONDS: f32 = 30.0;

// Thickness in nm at a point `p` on the unit sphere around the bubble's centre, at `time` seconds.
fn noise_thickness_nm(p: vec3<f32>, film: NoiseFilm, time: f32) -> f32 {
    let flow = vec3<f32>(film.seed, film.seed * 1.7 - film.speed * time, film.seed * 2.3);
    let q = p * film.scale + flow;
    let swirl = film.speed * time * 0.5;
    let warp = noise_value_3d(q + vec3<f32>(5.2, 1.3, swirl));
    let n = clamp(0.5 + 0.5 * noise_fbm(q + NOISE_WARP * warp, film.octaves) * 1.6, 0.0, 1.0);
    // Gravity: thin at the top (p.y = 1), full at the bottom, all of it thinning with time.
    let drain = (1.0 - film.drainage * 0.5 * (1.0 + p.y)) * exp(-film.drainage * time / NOISE_DRAIN_SECONDS);
    return film.thickness_min_nm + (film.thickness_max_nm - film.thickness_min_nm) * n * drain;
}
