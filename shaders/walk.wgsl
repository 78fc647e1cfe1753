// antik: one invocation per ant. Walks the d·n columns drawing a digit per column
// from the pheromone (eq. 6), decodes the path (eq. 5), evaluates FK and F (eq. 4).
// Writes each ant's packed path and (F, ‖A − T‖₁). No pheromone writes: the host
// does all bookkeeping.
//
// CPU twin: src/colony/walk.rs (`walk_ant`, `draw_digit`, `fk_err32`), with the
// same names and the same order of operations. Keep the structs in sync with
// src/backend/gpu/layout.rs (`Params`), src/colony/encoding.rs (`VarCodec32`) and
// src/math.rs (`Iso32`).

struct Params {
    problems: u32,     // problems in this dispatch (active slots)
    ants: u32,
    vars: u32,
    digits: u32,
    columns: u32,
    words: u32,
    iteration: u32,
    seed: u32,
    encoding: u32,     // 0 paper, 1 range, 2 gray
    model: u32,        // 0 edges, 1 positional
    table_len: u32,    // columns * 100 (edges) or columns * 10 (positional)
    row_stride: u32,   // threads per row of the 2-D dispatch grid
}

struct Var {
    kind: u32,         // 0 revolute, 1 prismatic
    rel: f32,          // 0, or the sign of a relative variable
    hi: f32,           // range: upper end of the encoded range
    pad: u32,
    base: f32,         // range: lower end of the encoded range
    step: f32,
    lim_lo: f32,
    lim_hi: f32,
}

struct Iso {
    r0: vec4<f32>,
    r1: vec4<f32>,
    r2: vec4<f32>,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> fixed_tf: array<Iso>;
@group(0) @binding(2) var<storage, read> vars: array<Var>;
@group(0) @binding(3) var<storage, read> targets: array<Iso>;
@group(0) @binding(4) var<storage, read> pheromone: array<f32>;  // per slot: table_len
@group(0) @binding(5) var<storage, read> active_ids: array<u32>;     // slot -> problem
@group(0) @binding(6) var<storage, read_write> paths: array<u32>;
@group(0) @binding(7) var<storage, read_write> scores: array<vec2<f32>>; // (F, err)
@group(0) @binding(8) var<storage, read> keys: array<u32>;          // problem -> random key

const MAX_VARS: u32 = 16u;

fn pcg_hash(x: u32) -> u32 {
    let state = x * 747796405u + 2891336453u;
    let word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
    return (word >> 22u) ^ word;
}

fn ant_key(seed: u32, problem: u32, iteration: u32, ant: u32) -> u32 {
    return pcg_hash(pcg_hash(pcg_hash(pcg_hash(seed) ^ problem) ^ iteration) ^ ant);
}

fn column_bits(key: u32, column: u32) -> u32 {
    return pcg_hash(key ^ (column * 0x9E3779B9u));
}

fn unit_f32(bits: u32) -> f32 {
    return f32(bits >> 8u) * (1.0 / 16777216.0);
}

// Digit with probability ∝ τ: u = U[0,1)·Σ, digit = how many of the first nine
// cumulative sums are ≤ u. The sums follow a fixed shallow tree, operation for
// operation as `row_cumsum` in walk.rs.
fn draw_digit(base: u32, bits: u32) -> u32 {
    var r: array<f32, 10>;
    for (var k = 0u; k < 10u; k++) {
        r[k] = pheromone[base + k];
    }
    let p01 = r[0] + r[1];
    let p23 = r[2] + r[3];
    let p45 = r[4] + r[5];
    let p67 = r[6] + r[7];
    let p89 = r[8] + r[9];
    let c3 = p01 + p23;
    let c5 = c3 + p45;
    let c7 = c3 + (p45 + p67);
    let total = c7 + p89;
    let u = unit_f32(bits) * total;
    var digit = select(0u, 1u, r[0] <= u);
    digit += select(0u, 1u, p01 <= u);
    digit += select(0u, 1u, p01 + r[2] <= u);
    digit += select(0u, 1u, c3 <= u);
    digit += select(0u, 1u, c3 + r[4] <= u);
    digit += select(0u, 1u, c5 <= u);
    digit += select(0u, 1u, c5 + r[6] <= u);
    digit += select(0u, 1u, c7 <= u);
    digit += select(0u, 1u, c7 + r[8] <= u);
    return digit;
}

// Cody–Waite reduction and Cephes' minimax polynomials (twin: math::sincos_f32).
fn sincos(x: f32) -> vec2<f32> {
    let k = round(x * 0.63661975);
    let r = ((x - k * 1.5703125) - k * 4.837513e-4) - k * 7.54979e-8;
    let z = r * r;
    let s = ((-1.9515296e-4 * z + 8.332161e-3) * z - 1.6666655e-1) * z * r + r;
    let c = ((2.4433157e-5 * z - 1.3887316e-3) * z + 4.1666646e-2) * z * z - 0.5 * z + 1.0;
    let q = i32(k) & 3;
    if q == 0 { return vec2<f32>(s, c); }
    if q == 1 { return vec2<f32>(c, -s); }
    if q == 2 { return vec2<f32>(-s, -c); }
    return vec2<f32>(-c, s);
}

fn mul_row(a: vec4<f32>, b: Iso) -> vec4<f32> {
    var m = a.x * b.r0 + a.y * b.r1 + a.z * b.r2;
    m.w = m.w + a.w;
    return m;
}

fn iso_mul(a: Iso, b: Iso) -> Iso {
    return Iso(mul_row(a.r0, b), mul_row(a.r1, b), mul_row(a.r2, b));
}

fn rot_row(r: vec4<f32>, sc: vec2<f32>) -> vec4<f32> {
    let x = r.x;
    let y = r.y;
    return vec4<f32>(sc.y * x + sc.x * y, sc.y * y - sc.x * x, r.z, r.w);
}

fn post_motion(t: Iso, kind: u32, q: f32) -> Iso {
    if kind == 0u {
        let sc = sincos(q);
        return Iso(rot_row(t.r0, sc), rot_row(t.r1, sc), rot_row(t.r2, sc));
    }
    var o = t;
    o.r0.w = o.r0.w + q * o.r0.z;
    o.r1.w = o.r1.w + q * o.r1.z;
    o.r2.w = o.r2.w + q * o.r2.z;
    return o;
}

fn norm1(a: Iso, t: Iso) -> f32 {
    let s = abs(a.r0 - t.r0) + abs(a.r1 - t.r1) + abs(a.r2 - t.r2);
    return max(max(max(max(0.0, s.x), s.y), s.z), s.w);
}

fn decode(v: Var, n: u32, sign: u32) -> f32 {
    if params.encoding == 0u {
        let x = f32(n) * v.step;
        return select(x, -x, (sign & 1u) == 1u);
    }
    return clamp(v.base + f32(n) * v.step, v.base, v.hi);
}

@compute @workgroup_size(64)
fn walk(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x + gid.y * params.row_stride;
    if i >= params.problems * params.ants {
        return;
    }
    let slot = i / params.ants;
    let ant = i % params.ants;
    let problem = active_ids[slot];
    let key = ant_key(params.seed, keys[problem], params.iteration, ant);
    let table = slot * params.table_len;
    let n = params.vars;
    let d = params.digits;
    let out = i * params.words;

    var x: array<f32, MAX_VARS>;
    var prev = 0u;
    var col = 0u;
    var word = 0u;
    for (var k = 0u; k < n; k++) {
        var mag = 0u;
        var sign = 0u;
        var flip = 0u;
        for (var j = 0u; j < d; j++) {
            // Edges: a 10×10 block per column, row = previous digit; positional: one row.
            let row_base = select(col * 100u + prev * 10u, col * 10u, params.model == 1u);
            let digit = draw_digit(table + row_base, column_bits(key, col));
            word = word | (digit << (4u * (col % 8u)));
            if col % 8u == 7u {
                paths[out + col / 8u] = word;
                word = 0u;
            }
            if params.encoding == 0u && j == 0u {
                sign = digit;
            } else if params.encoding == 2u {
                let b = select(digit, 9u - digit, flip == 1u);
                flip = flip ^ (digit & 1u);
                mag = mag * 10u + b;
            } else {
                mag = mag * 10u + digit;
            }
            prev = digit;
            col += 1u;
        }
        x[k] = decode(vars[k], mag, sign);
    }
    if col % 8u != 0u {
        paths[out + col / 8u] = word;
    }
    for (var k = n - 1u; k >= 1u; k--) {
        let rel = vars[k].rel;
        if rel != 0.0 {
            x[k] = rel * (x[k] - x[k - 1u]);
        }
    }
    var in_limits = 0u;
    for (var k = 0u; k < n; k++) {
        in_limits += select(0u, 1u, x[k] >= vars[k].lim_lo && x[k] <= vars[k].lim_hi);
    }
    var t = fixed_tf[0];
    for (var k = 0u; k < n; k++) {
        t = post_motion(t, vars[k].kind, x[k]);
        t = iso_mul(t, fixed_tf[k + 1u]);
    }
    let err = norm1(t, targets[problem]);
    scores[i] = vec2<f32>(1.0 / (1.0 + err) + f32(in_limits), err);
}
