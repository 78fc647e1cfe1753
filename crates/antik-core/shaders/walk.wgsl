// antik: one invocation per ant. Walks the d·n columns drawing a digit per column
// from the pheromone (eq. 6), decodes the path (eq. 5), optionally improves the
// point by `local_steps` Levenberg–Marquardt steps in f32 (the memetic colony's
// local search), and evaluates FK and F (eq. 4). Writes each ant's packed path (as
// walked), its final joint values and (F, ‖A − T‖₁, position error, rotation
// error). No pheromone writes: the host does all bookkeeping.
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
    local_steps: u32,  // LM steps per ant after the walk (0 = none)
    lambda: f32,       // initial LM damping
    ls_done: f32,      // the local search stops below this squared error
    ls_stall: f32,     // ... and as stalled above this ratio over two steps (0 = never)
    mask_p: vec4<f32>, // partial poses: x y z of the target frame (1 constrained, 0 free); w = 1 when partial
    mask_r: vec4<f32>, // ... rx ry rz; w = 1 + the free rotation axis when exactly one is (the swing), else 0
    spheres: u32,      // the model's collision spheres (0 without a world in the kernel)
    shapes: u32,       // the world's obstacles (0: none in the kernel)
    links: u32,        // pairs of links in the self-collision checks (0: none)
    margin: f32,       // the local search's activation margin (metres)
}

struct Var {
    kind: u32,         // 0 revolute, 1 prismatic
    rel: f32,          // 0, or the sign of a relative variable
    hi: f32,           // range: upper end of the encoded range
    max_step: f32,     // largest move in one local-search step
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
@group(0) @binding(7) var<storage, read_write> scores: array<vec4<f32>>; // (F, err, pos, rot)
@group(0) @binding(8) var<storage, read> keys: array<u32>;          // problem -> random key
@group(0) @binding(9) var<storage, read_write> xs: array<f32>;      // per ant: vars values
@group(0) @binding(10) var<storage, read> spheres: array<vec4<f32>>; // centre in its joint's frame, radius; then the links' bounds
@group(0) @binding(11) var<storage, read> sphere_joint: array<u32>;  // the free variable it moves after (NONE: none)
@group(0) @binding(12) var<storage, read> shapes: array<vec4<f32>>;  // 16 values an obstacle (src/kernel/world.rs)
// Self pairs: `params.links` link pairs (both bounds' indices into `spheres`, the
// range of their sphere pairs in this buffer), then the sphere pairs (both
// spheres, the bits of the distance below which they collide).
@group(0) @binding(13) var<storage, read> pairs: array<vec4<u32>>;

const NONE: u32 = 0xffffffffu;

// Value i of obstacle o's 16 (its code first: 0 cuboid, 1 sphere, 2 capsule, 3
// cylinder, 4 half-space; the layout of src/kernel/world.rs `encode`).
fn sv(o: u32, i: u32) -> f32 {
    return shapes[4u * o + i / 4u][i % 4u];
}

// `p` in the frame of obstacle o's rotation rows (values 1..9) and origin (10..12).
fn sdf_local(o: u32, p: vec3<f32>) -> vec3<f32> {
    let d = vec3<f32>(p.x - sv(o, 10u), p.y - sv(o, 11u), p.z - sv(o, 12u));
    return vec3<f32>(
        sv(o, 1u) * d.x + sv(o, 4u) * d.y + sv(o, 7u) * d.z,
        sv(o, 2u) * d.x + sv(o, 5u) * d.y + sv(o, 8u) * d.z,
        sv(o, 3u) * d.x + sv(o, 6u) * d.y + sv(o, 9u) * d.z,
    );
}

fn dot3(a: vec3<f32>, b: vec3<f32>) -> f32 {
    return a.x * b.x + a.y * b.y + a.z * b.z;
}

// The signed distance from `p` to obstacle o (CPU twin: `world::sdf32`).
fn sdf(o: u32, p: vec3<f32>) -> f32 {
    let kind = sv(o, 0u);
    if kind == 0.0 {
        let l = sdf_local(o, p);
        let q = vec3<f32>(abs(l.x) - sv(o, 13u), abs(l.y) - sv(o, 14u), abs(l.z) - sv(o, 15u));
        let e = vec3<f32>(max(q.x, 0.0), max(q.y, 0.0), max(q.z, 0.0));
        return sqrt(dot3(e, e)) + min(max(q.x, max(q.y, q.z)), 0.0);
    } else if kind == 1.0 {
        let d = vec3<f32>(p.x - sv(o, 1u), p.y - sv(o, 2u), p.z - sv(o, 3u));
        return sqrt(dot3(d, d)) - sv(o, 4u);
    } else if kind == 2.0 {
        let ab = vec3<f32>(sv(o, 4u) - sv(o, 1u), sv(o, 5u) - sv(o, 2u), sv(o, 6u) - sv(o, 3u));
        let ap = vec3<f32>(p.x - sv(o, 1u), p.y - sv(o, 2u), p.z - sv(o, 3u));
        let len2 = dot3(ab, ab);
        var t = 0.0;
        if len2 > 0.0 {
            t = clamp(dot3(ap, ab) / len2, 0.0, 1.0);
        }
        let d = vec3<f32>(ap.x - ab.x * t, ap.y - ab.y * t, ap.z - ab.z * t);
        return sqrt(dot3(d, d)) - sv(o, 7u);
    } else if kind == 3.0 {
        let l = sdf_local(o, p);
        let dr = sqrt(l.x * l.x + l.y * l.y) - sv(o, 13u);
        let dz = abs(l.z) - sv(o, 14u);
        let a = max(dr, 0.0);
        let b = max(dz, 0.0);
        return sqrt(a * a + b * b) + min(max(dr, dz), 0.0);
    }
    return sv(o, 1u) * (p.x - sv(o, 4u)) + sv(o, 2u) * (p.y - sv(o, 5u)) + sv(o, 3u) * (p.z - sv(o, 6u));
}

const MAX_VARS: u32 = 16u;
// Pipeline constant: false compiles the local search out (the pure colony's kernel).
override LOCAL_SEARCH: bool = true;
const TRI: u32 = 136u;  // MAX_VARS·(MAX_VARS + 1)/2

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

// atan2(y, x) for y >= 0: Cephes' atanf with the range reduced by selects, twin of
// `atan2_pos32` (so that both backends use one formula).
fn atan2_pos(y: f32, x: f32) -> f32 {
    let pi = 3.14159265358979;
    let q = y / abs(x);
    let big = q > 2.4142136;
    let mid = q > 0.41421357;
    let base = select(select(0.0, 0.25 * pi, mid), 0.5 * pi, big);
    let t = select(select(q, (q - 1.0) / (q + 1.0), mid), -1.0 / q, big);
    let z = t * t;
    var r = base + (((8.0537445e-2 * z - 1.3877686e-1) * z + 1.9977711e-1) * z - 3.333295e-1) * z * t + t;
    r = select(r, 0.0, y == 0.0);
    return select(r, pi - r, x < 0.0);
}

// (p_T − p, θ·u): twin of `residual32`.
fn residual(a: Iso, b: Iso) -> array<f32, 6> {
    var w = vec3<f32>(0.0, 0.0, 0.0);
    var tr = 0.0;
    for (var c = 0u; c < 3u; c++) {
        w.x += a.r1[c] * b.r2[c] - a.r2[c] * b.r1[c];
        w.y += a.r2[c] * b.r0[c] - a.r0[c] * b.r2[c];
        w.z += a.r0[c] * b.r1[c] - a.r1[c] * b.r0[c];
        tr += a.r0[c] * b.r0[c] + a.r1[c] * b.r1[c] + a.r2[c] * b.r2[c];
    }
    let sn = 0.5 * sqrt(w.x * w.x + w.y * w.y + w.z * w.z);
    let angle = atan2_pos(sn, 0.5 * (tr - 1.0));
    let k = select(0.5, 0.5 * angle / sn, sn > 1e-7);
    return array<f32, 6>(b.r0.w - a.r0.w, b.r1.w - a.r1.w, b.r2.w - a.r2.w,
                         k * w.x, k * w.y, k * w.z);
}

fn partial() -> bool {
    return params.mask_p.w > 0.5;
}

// A base-frame 6-vector in the target's frame, the free components zeroed: twin of
// `masked32`.
fn masked(g: Iso, v: array<f32, 6>) -> array<f32, 6> {
    var o: array<f32, 6>;
    for (var j = 0u; j < 3u; j++) {
        o[j] = (g.r0[j] * v[0] + g.r1[j] * v[1] + g.r2[j] * v[2]) * params.mask_p[j];
        o[3u + j] = (g.r0[j] * v[3] + g.r1[j] * v[4] + g.r2[j] * v[5]) * params.mask_r[j];
    }
    return o;
}

// The swing turning the tool's axis k onto the target's, in the target frame: twin
// of `swing32`.
fn swing(t: Iso, g: Iso, k: u32) -> vec3<f32> {
    var u = vec3<f32>(0.0, 0.0, 0.0);
    for (var j = 0u; j < 3u; j++) {
        u[j] = g.r0[j] * t.r0[k] + g.r1[j] * t.r1[k] + g.r2[j] * t.r2[k];
    }
    var c = vec3<f32>(u.y, -u.x, 0.0);
    if k == 0u {
        c = vec3<f32>(0.0, u.z, -u.y);
    } else if k == 1u {
        c = vec3<f32>(-u.z, 0.0, u.x);
    }
    let s = sqrt(c.x * c.x + c.y * c.y + c.z * c.z);
    let f = select(1.0, atan2(s, u[k]) / s, s > 1e-7);
    return vec3<f32>(f * c.x, f * c.y, f * c.z);
}

// The masked error of a partial pose from the base-frame error `e` of `t`: twin of
// `partial_residual32`.
fn partial_residual(t: Iso, g: Iso, e: array<f32, 6>) -> array<f32, 6> {
    var o = masked(g, e);
    let k = u32(params.mask_r.w + 0.5);
    if k > 0u {
        let w = swing(t, g, k - 1u);
        o[3] = w.x * params.mask_r.x;
        o[4] = w.y * params.mask_r.y;
        o[5] = w.z * params.mask_r.z;
    }
    return o;
}

fn l1(e: array<f32, 6>) -> f32 {
    return abs(e[0]) + abs(e[1]) + abs(e[2]) + abs(e[3]) + abs(e[4]) + abs(e[5]);
}

// The error in F: twin of `pose_err32`.
fn pose_err(t: Iso, g: Iso) -> f32 {
    if partial() {
        return l1(partial_residual(t, g, residual(t, g)));
    }
    return norm1(t, g);
}

// F, its error, position error, rotation angle: twin of `score`.
fn score(t: Iso, g: Iso, in_limits: u32) -> vec4<f32> {
    var err = 0.0;
    var e = residual(t, g);
    if partial() {
        e = partial_residual(t, g, e);
        err = l1(e);
    } else {
        err = norm1(t, g);
    }
    let pos = sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
    let rot = sqrt(e[3] * e[3] + e[4] * e[4] + e[5] * e[5]);
    return vec4<f32>(1.0 / (1.0 + err) + f32(in_limits), err, pos, rot);
}

fn tri(i: u32, j: u32) -> u32 {
    return i * (i + 1u) / 2u + j;
}

struct LmEval {
    cost: f32,
    tool: Iso,
}

// Squared error, JᵀJ (packed lower) and Jᵀe at x: twin of `lm_system`.
fn lm_system(problem: u32, x: ptr<function, array<f32, MAX_VARS>>,
             a: ptr<function, array<f32, TRI>>, gv: ptr<function, array<f32, MAX_VARS>>) -> LmEval {
    let n = params.vars;
    var z: array<vec3<f32>, MAX_VARS>;
    var p: array<vec3<f32>, MAX_VARS>;
    var t = fixed_tf[0];
    // With a world in the kernel: the penalty's rows, accumulated into a and gv
    // (zeroed first), to which the pose's part is then added.
    var pc = 0.0;
    let world = params.shapes > 0u || params.links > 0u;
    var fr: array<Iso, MAX_VARS>;
    if world {
        for (var i = 0u; i < n; i++) {
            (*gv)[i] = 0.0;
            for (var j = 0u; j <= i; j++) {
                (*a)[tri(i, j)] = 0.0;
            }
        }
    }
    for (var k = 0u; k < n; k++) {
        z[k] = vec3<f32>(t.r0.z, t.r1.z, t.r2.z);
        p[k] = vec3<f32>(t.r0.w, t.r1.w, t.r2.w);
        t = post_motion(t, vars[k].kind, (*x)[k]);
        if world {
            world_rows(k, t, &z, &p, &pc, gv, a);
            fr[k] = t;
        }
        t = iso_mul(t, fixed_tf[k + 1u]);
    }
    if params.links > 0u {
        self_rows(&fr, &z, &p, &pc, gv, a);
    }
    var e = residual(t, targets[problem]);
    var jac: array<array<f32, 6>, MAX_VARS>;
    for (var k = 0u; k < n; k++) {
        let zk = z[k];
        if vars[k].kind == 0u {
            let d = vec3<f32>(t.r0.w - p[k].x, t.r1.w - p[k].y, t.r2.w - p[k].z);
            jac[k] = array<f32, 6>(zk.y * d.z - zk.z * d.y, zk.z * d.x - zk.x * d.z,
                                   zk.x * d.y - zk.y * d.x, zk.x, zk.y, zk.z);
        } else {
            jac[k] = array<f32, 6>(zk.x, zk.y, zk.z, 0.0, 0.0, 0.0);
        }
    }
    if partial() {
        let g = targets[problem];
        e = partial_residual(t, g, e);
        for (var k = 0u; k < n; k++) {
            jac[k] = masked(g, jac[k]);
        }
    }
    for (var i = 0u; i < n; i++) {
        var s = 0.0;
        for (var r = 0u; r < 6u; r++) {
            s += jac[i][r] * e[r];
        }
        if world {
            (*gv)[i] = s + (*gv)[i];
        } else {
            (*gv)[i] = s;
        }
        for (var j = 0u; j <= i; j++) {
            var q = 0.0;
            for (var r = 0u; r < 6u; r++) {
                q += jac[i][r] * jac[j][r];
            }
            if world {
                (*a)[tri(i, j)] = q + (*a)[tri(i, j)];
            } else {
                (*a)[tri(i, j)] = q;
            }
        }
    }
    var c = 0.0;
    for (var r = 0u; r < 6u; r++) {
        c += e[r] * e[r];
    }
    if world {
        c = c + pc;
    }
    return LmEval(c, t);
}

// (A + λ·(I + diag A))·δ = g by Cholesky: twin of `lm_solve`.
fn lm_solve(a: ptr<function, array<f32, TRI>>, g: ptr<function, array<f32, MAX_VARS>>,
            lambda: f32) -> array<f32, MAX_VARS> {
    let n = params.vars;
    var l: array<f32, TRI>;
    for (var i = 0u; i < n; i++) {
        for (var j = 0u; j <= i; j++) {
            var s = (*a)[tri(i, j)];
            for (var k = 0u; k < j; k++) {
                s -= l[tri(i, k)] * l[tri(j, k)];
            }
            if i == j {
                s += lambda * (1.0 + (*a)[tri(i, i)]);
                l[tri(i, i)] = sqrt(max(s, 1e-20));
            } else {
                l[tri(i, j)] = s / l[tri(j, j)];
            }
        }
    }
    var y: array<f32, MAX_VARS>;
    for (var i = 0u; i < n; i++) {
        var s = (*g)[i];
        for (var k = 0u; k < i; k++) {
            s -= l[tri(i, k)] * y[k];
        }
        y[i] = s / l[tri(i, i)];
    }
    for (var ii = 0u; ii < n; ii++) {
        let i = n - 1u - ii;
        var s = y[i];
        for (var k = i + 1u; k < n; k++) {
            s -= l[tri(k, i)] * y[k];
        }
        y[i] = s / l[tri(i, i)];
    }
    return y;
}

// The memetic colony's local search: twin of `local_search`.
fn local_search(problem: u32, x: ptr<function, array<f32, MAX_VARS>>) -> Iso {
    let n = params.vars;
    for (var k = 0u; k < n; k++) {
        (*x)[k] = clamp((*x)[k], vars[k].lim_lo, vars[k].lim_hi);
    }
    var a: array<f32, TRI>;
    var g: array<f32, MAX_VARS>;
    var best = lm_system(problem, x, &a, &g);
    var lambda = params.lambda;
    var at: array<f32, TRI>;
    var gt: array<f32, MAX_VARS>;
    var xt: array<f32, MAX_VARS>;
    // Squared errors one and two steps before, for the stall rule.
    var h1 = 3.4e38;
    var h2 = 3.4e38;
    let floor = 1e6 * params.ls_done;
    for (var s = 0u; s < params.local_steps; s++) {
        let stalled = params.ls_stall > 0.0 && s >= 2u && best.cost > params.ls_stall * h2
            && best.cost > floor;
        h2 = h1;
        h1 = best.cost;
        if best.cost < params.ls_done || stalled {
            break;
        }
        var step = lm_solve(&a, &g, lambda);
        // One pass of an active set: joints at a limit that the step pushes outward
        // are held and the rest is solved again.
        var held = false;
        var ah = a;
        var gh = g;
        for (var k = 0u; k < n; k++) {
            let lo = vars[k].lim_lo;
            let hi = vars[k].lim_hi;
            if ((*x)[k] <= lo && step[k] < 0.0) || ((*x)[k] >= hi && step[k] > 0.0) {
                held = true;
                for (var j = 0u; j < n; j++) {
                    ah[select(tri(j, k), tri(k, j), j <= k)] = 0.0;
                }
                ah[tri(k, k)] = 1.0;
                gh[k] = 0.0;
            }
        }
        if held {
            step = lm_solve(&ah, &gh, lambda);
        }
        var over = 1.0;
        for (var k = 0u; k < n; k++) {
            over = max(over, abs(step[k]) / vars[k].max_step);
        }
        let shrink = 1.0 / over;
        for (var k = 0u; k < n; k++) {
            xt[k] = clamp((*x)[k] + step[k] * shrink, vars[k].lim_lo, vars[k].lim_hi);
        }
        let trial = lm_system(problem, &xt, &at, &gt);
        if trial.cost < best.cost {
            best = trial;
            for (var k = 0u; k < n; k++) {
                (*x)[k] = xt[k];
            }
            a = at;
            g = gt;
            lambda = max(lambda * 0.2, 1e-7);
        } else {
            lambda = min(lambda * 5.0, 1e7);
        }
    }
    return best.tool;
}

fn decode(v: Var, n: u32, sign: u32) -> f32 {
    if params.encoding == 0u {
        let x = f32(n) * v.step;
        return select(x, -x, (sign & 1u) == 1u);
    }
    return clamp(v.base + f32(n) * v.step, v.base, v.hi);
}

// The gradient of `sdf` by central differences of 1 mm (twin: `world::sdf_grad32`).
fn sdf_grad(o: u32, c: vec3<f32>) -> vec3<f32> {
    let h = 1e-3;
    var g: vec3<f32>;
    for (var i = 0u; i < 3u; i++) {
        var a = c;
        var b = c;
        a[i] += h;
        b[i] -= h;
        g[i] = (sdf(o, a) - sdf(o, b)) / (2.0 * h);
    }
    return g;
}

// The centre of a sphere (centre xyz in the frame `t`, radius w) in the base frame
// (twin: `world::sphere_center32`).
fn sphere_center(t: Iso, s: vec4<f32>) -> vec3<f32> {
    return vec3<f32>(
        t.r0.x * s.x + t.r0.y * s.y + t.r0.z * s.z + t.r0.w,
        t.r1.x * s.x + t.r1.y * s.y + t.r1.z * s.z + t.r1.w,
        t.r2.x * s.x + t.r2.y * s.y + t.r2.z * s.z + t.r2.w,
    );
}

// `n · ∂c/∂x_v` for a point `c` and variable v of axis `zv` through `pv` (twin:
// `world::moved`).
fn moved(nv: vec3<f32>, c: vec3<f32>, zv: vec3<f32>, pv: vec3<f32>, kind: u32) -> f32 {
    if kind == 0u {
        let d = vec3<f32>(c.x - pv.x, c.y - pv.y, c.z - pv.z);
        return nv.x * (zv.y * d.z - zv.z * d.y)
            + nv.y * (zv.z * d.x - zv.x * d.z)
            + nv.z * (zv.x * d.y - zv.y * d.x);
    }
    return dot3(nv, zv);
}

// A check `depth` inside the margin, its row's first top + 1 entries added to the
// cost, Jᵀe and JᵀJ (twin: `PenaltyRows::accumulate`).
fn accumulate(row: ptr<function, array<f32, MAX_VARS>>, top: u32, depth: f32,
              pc: ptr<function, f32>, pg: ptr<function, array<f32, MAX_VARS>>,
              pa: ptr<function, array<f32, TRI>>) {
    *pc += depth * depth;
    for (var i = 0u; i <= top; i++) {
        (*pg)[i] += (*row)[i] * depth;
        for (var jj = 0u; jj <= i; jj++) {
            (*pa)[tri(i, jj)] += (*row)[i] * (*row)[jj];
        }
    }
}

// The penalty's rows of the spheres moving with variable k (frame t after its
// motion) closer to an obstacle than the margin, added to the cost, Jᵀe and JᵀJ
// (twin: `world::PenaltyRows::add`).
fn world_rows(k: u32, t: Iso, z: ptr<function, array<vec3<f32>, MAX_VARS>>,
              p: ptr<function, array<vec3<f32>, MAX_VARS>>, pc: ptr<function, f32>,
              pg: ptr<function, array<f32, MAX_VARS>>, pa: ptr<function, array<f32, TRI>>) {
    for (var j = 0u; j < params.spheres; j++) {
        if sphere_joint[j] != k {
            continue;
        }
        let s = spheres[j];
        let c = sphere_center(t, s);
        for (var o = 0u; o < params.shapes; o++) {
            let depth = s.w + params.margin - sdf(o, c);
            if depth <= 0.0 {
                continue;
            }
            let nv = sdf_grad(o, c);
            var row: array<f32, MAX_VARS>;
            for (var v = 0u; v <= k; v++) {
                row[v] = moved(nv, c, (*z)[v], (*p)[v], vars[v].kind);
            }
            accumulate(&row, k, depth, pc, pg, pa);
        }
    }
}

// The centre of entry j of `spheres` (a sphere or a link's bound) after the
// motions `fr` (twin: `world::placed`).
fn placed(j: u32, fr: ptr<function, array<Iso, MAX_VARS>>) -> vec3<f32> {
    let s = spheres[j];
    let k = sphere_joint[j];
    if k == NONE {
        return vec3<f32>(s.x, s.y, s.z);
    }
    return sphere_center((*fr)[k], s);
}

fn dist(a: vec3<f32>, b: vec3<f32>) -> f32 {
    let d = vec3<f32>(a.x - b.x, a.y - b.y, a.z - b.z);
    return sqrt(dot3(d, d));
}

// Whether link pair l's bounds are `margin` apart (its sphere pairs then are).
fn links_apart(l: vec4<u32>, fr: ptr<function, array<Iso, MAX_VARS>>, margin: f32) -> bool {
    return dist(placed(l.x, fr), placed(l.y, fr)) - (spheres[l.x].w + spheres[l.y].w) >= margin;
}

// How deep the self pairs' spheres sit in each other (twin: `each_pair` in
// `world::penalty32`).
fn self_penalty(fr: ptr<function, array<Iso, MAX_VARS>>) -> f32 {
    var pen = 0.0;
    for (var l = 0u; l < params.links; l++) {
        let e = pairs[l];
        if links_apart(e, fr, 0.0) {
            continue;
        }
        for (var q = e.z; q < e.w; q++) {
            let pr = pairs[q];
            let depth = bitcast<f32>(pr.z) + 0.0 - dist(placed(pr.x, fr), placed(pr.y, fr));
            if depth > 0.0 {
                pen += depth;
            }
        }
    }
    return pen;
}

// The rows of the self pairs closer than the margin: row_v = n · (∂cᵢ/∂x_v −
// ∂cⱼ/∂x_v), n from cⱼ to cᵢ (twin: `PenaltyRows::add_pairs`).
fn self_rows(fr: ptr<function, array<Iso, MAX_VARS>>, z: ptr<function, array<vec3<f32>, MAX_VARS>>,
             p: ptr<function, array<vec3<f32>, MAX_VARS>>, pc: ptr<function, f32>,
             pg: ptr<function, array<f32, MAX_VARS>>, pa: ptr<function, array<f32, TRI>>) {
    for (var l = 0u; l < params.links; l++) {
        let e = pairs[l];
        if links_apart(e, fr, params.margin) {
            continue;
        }
        for (var q = e.z; q < e.w; q++) {
            let pr = pairs[q];
            let ci = placed(pr.x, fr);
            let cj = placed(pr.y, fr);
            let d = dist(ci, cj);
            let depth = bitcast<f32>(pr.z) + params.margin - d;
            if depth <= 0.0 {
                continue;
            }
            var nv = vec3<f32>(0.0, 0.0, 1.0);
            if d > 1e-12 {
                nv = vec3<f32>((ci.x - cj.x) / d, (ci.y - cj.y) / d, (ci.z - cj.z) / d);
            }
            let ki = sphere_joint[pr.x];
            let kj = sphere_joint[pr.y];
            var top = max(ki, kj);
            if ki == NONE {
                top = kj;
            } else if kj == NONE {
                top = ki;
            }
            var row: array<f32, MAX_VARS>;
            for (var v = 0u; v <= top; v++) {
                var acc = 0.0;
                if ki != NONE && v <= ki {
                    acc += moved(nv, ci, (*z)[v], (*p)[v], vars[v].kind);
                }
                if kj != NONE && v <= kj {
                    acc -= moved(nv, cj, (*z)[v], (*p)[v], vars[v].kind);
                }
                row[v] = acc;
            }
            accumulate(&row, top, depth, pc, pg, pa);
        }
    }
}

// How deep the moving spheres sit inside the obstacles at `x` (CPU twin:
// `world::penalty32`).
fn world_penalty(x: ptr<function, array<f32, MAX_VARS>>) -> f32 {
    var t = fixed_tf[0];
    var pen = 0.0;
    var fr: array<Iso, MAX_VARS>;
    for (var k = 0u; k < params.vars; k++) {
        t = post_motion(t, vars[k].kind, (*x)[k]);
        fr[k] = t;
        for (var j = 0u; j < params.spheres; j++) {
            if sphere_joint[j] != k {
                continue;
            }
            let s = spheres[j];
            let c = sphere_center(t, s);
            for (var o = 0u; o < params.shapes; o++) {
                pen += max(s.w - sdf(o, c), 0.0);
            }
        }
        t = iso_mul(t, fixed_tf[k + 1u]);
    }
    return pen + self_penalty(&fr);
}

// An ant's score with the world's penalty (CPU twin: `world::with_world`): F pays
// for the penetration, and so does the position error (a colliding ant is no hit).
fn with_world(x: ptr<function, array<f32, MAX_VARS>>, in_limits: u32, s: vec4<f32>) -> vec4<f32> {
    if params.shapes == 0u && params.links == 0u {
        return s;
    }
    let pen = world_penalty(x);
    if pen <= 0.0 {
        return s;
    }
    let pos = select(s.z, s.z + pen, s.z >= 0.0);
    return vec4<f32>(1.0 / (1.0 + (s.y + pen)) + f32(in_limits), s.y, pos, s.w);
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
    if LOCAL_SEARCH && params.local_steps > 0u {
        let tool = local_search(problem, &x);
        in_limits = n;
        scores[i] = with_world(&x, in_limits, score(tool, targets[problem], in_limits));
    } else {
        var t = fixed_tf[0];
        for (var k = 0u; k < n; k++) {
            t = post_motion(t, vars[k].kind, x[k]);
            t = iso_mul(t, fixed_tf[k + 1u]);
        }
        let err = pose_err(t, targets[problem]);
        scores[i] = with_world(&x, in_limits, vec4<f32>(1.0 / (1.0 + err) + f32(in_limits), err, -1.0, -1.0));
    }
    for (var k = 0u; k < n; k++) {
        xs[i * n + k] = x[k];
    }
}
