// Stability of the positive-frequency modes at every grid point (docs/MODEL.md §3).
//
// Twin of src/cpu/stability.rs: same functions, same arithmetic, in R: f32 as
// written here, f64 in the build src/gpu.rs derives where the adapter has
// SHADER_F64 (PRECISION BEGIN .. END below; inputs are then f64 too and the
// output is stored as f32, as the CPU twin's f64 path does). One
// invocation handles one run of RUN consecutive points along x for one mode
// group: Aberth-Ehrlich from the Newton polygon for the first point (cold),
// Newton from the neighbour's roots for the others (warm; predicted linearly
// from the two previous points once two warm points follow each other, as the
// twin's `stability_run`), cold again when the warm roots fail the Vieta checks. Output per point:
// vec4(largest growth rate, its frequency, body growth rate, wheelset growth rate),
// ABSENT for a missing constituent, FAILED where the roots failed their checks
// (the host recomputes those points in f64). A second entry point, `main_compact`,
// runs the same points and writes only what a map of the field needs: per point
// the largest growth rate and a label byte (`label_byte`), 5 bytes per point.

const RUN: u32 = 16u;
const MAXD: u32 = 6u;
const COLD_ITER: u32 = 80u;
const WARM_ITER: u32 = 12u;
const NO_WARM: u32 = 1000u;
// The warm Newton of degrees 6 and 4 written for ILP (`newton6`, `newton4`: the
// roots' Horner chains interleaved and unrolled, for a GPU's latency) rather than
// root after root (`newton`, for a CPU running invocations side by side in SIMD
// lanes: lavapipe spends about 1/6 less CPU time so, 2026-12-17). The roots are
// the same, bit for bit (tests/gpu_compact.rs, tests/gpu_f64.rs); src/gpu.rs sets
// it false on a software adapter.
override ILP: bool = true;
// Parameter codes: the registry in src/model.rs (`registry!`) declares them and
// the field each sets; tests/registry.rs checks these and `Params` against it.
const P_SPEED: u32 = 0u;
const P_EPS2: u32 = 1u;
const P_G: u32 = 2u;
const P_KAPPA: u32 = 3u;
const P_EPS2G: u32 = 4u;
const P_ALPHA: u32 = 5u;
const P_ETA: u32 = 6u;
const P_NONE: u32 = 255u;
// The output markers, abstract so that they are R or f32 where used.
const ABSENT = -3.0e38;
const FAILED = 3.0e38;
// PRECISION BEGIN: the compute type R and its tolerances. This is the f32 build;
// src/gpu.rs builds the f64 twin (`F64_HEADER`, where the adapter has SHADER_F64) by
// replacing the lines from here to PRECISION END with their f64 values: f64 EPS
// and real_tol as the CPU twin uses in f64 (src/cpu/stability.rs), f64 inputs.
alias R = f32;
const EPS: R = 1.1920929e-7;
// sqrt(EPS) = 2^-11.5 (naga cannot evaluate sqrt of an f64 constant)
const SQRT_EPS: R = 3.4526698e-4;
// f32 roots of a real polynomial come with |Im| of a few ulps of |s|
const REAL_TOL: R = 1e-4;
const R_MAX: R = 3.4028235e38;
// log of a coefficient's size for the Newton polygon's start (f32 in both builds)
fn start_log(a: R) -> f32 {
    return log(a);
}
// PRECISION END
const WORKGROUP: u32 = 64u;
// The label byte of `main_compact` (twin: `crate::kernel::label_byte`).
const LABEL_BODY_TOP: u32 = 1u;
const LABEL_WHEEL_TOP: u32 = 2u;
const LABEL_BODY_UNSTABLE: u32 = 4u;
const LABEL_WHEEL_UNSTABLE: u32 = 8u;
const LABEL_BODY: u32 = 16u;
const LABEL_WHEEL: u32 = 32u;
const LABEL_FAILED: u32 = 128u;
// vec4 blocks per run in `main_compact`'s output: RUN growth rates, RUN label bytes
const COMPACT_BLOCK: u32 = RUN * 5u / 16u;

struct Params {
    alpha: R,
    j: R,
    mu: R,
    mu_lat: R,
    eps2: R,
    eps2g: R,
    g: R,
    kappa: R,
    v: R,
    rho_b0: R,
    rho_b1: R,
    n_groups: u32,
    x_param: u32,
    y_param: u32,
    nx: u32,
    ny: u32,
    eta: R,
    pad0: R,
    pad1: R,
    pad2: R,
}

struct Point {
    alpha: R,
    rho_b: R,
    j: R,
    mu: R,
    mu_lat: R,
    eps2: R,
    eps2g: R,
    g: R,
    kappa: R,
    eta: R,
    v: R,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> xs: array<R>;
@group(0) @binding(2) var<storage, read> ys: array<R>;
@group(0) @binding(3) var<storage, read_write> out: array<vec4<f32>>;

fn cmul(a: vec2<R>, b: vec2<R>) -> vec2<R> {
    return vec2<R>(a.x * b.x - a.y * b.y, a.x * b.y + a.y * b.x);
}

// Smith's division
fn cdiv(a: vec2<R>, b: vec2<R>) -> vec2<R> {
    if (abs(b.x) >= abs(b.y)) {
        let r = b.y / b.x;
        let d = b.x + b.y * r;
        return vec2<R>((a.x + a.y * r) / d, (a.y - a.x * r) / d);
    }
    let r = b.x / b.y;
    let d = b.x * r + b.y;
    return vec2<R>((a.x * r + a.y) / d, (a.y * r - a.x) / d);
}

fn cnorm(a: vec2<R>) -> R {
    let m = max(abs(a.x), abs(a.y));
    if (m == 0.0) {
        return 0.0;
    }
    let b = a / m;
    return m * sqrt(b.x * b.x + b.y * b.y);
}

fn finite(x: R) -> bool {
    // false for NaN (x != x) and for +-inf
    return x == x && abs(x) <= R_MAX;
}

// `finite` of an output value (f32 in both builds)
fn finite32(x: f32) -> bool {
    return x == x && abs(x) <= 3.4028235e38;
}

fn cfinite(a: vec2<R>) -> bool {
    return finite(a.x) && finite(a.y);
}

// Sets the field a parameter code names: the table `registry!` in src/model.rs
// (tests/registry.rs checks each case against it).
fn set_param(p: ptr<function, Point>, code: u32, value: R) {
    switch code {
        case P_SPEED: { (*p).v = value; }
        case P_EPS2: { (*p).eps2 = value; }
        case P_G: { (*p).g = value; }
        case P_KAPPA: { (*p).kappa = value; }
        case P_EPS2G: { (*p).eps2g = value; }
        case P_ALPHA: { (*p).alpha = value; }
        case P_ETA: { (*p).eta = value; }
        default: {}
    }
}

struct Poly {
    c: array<vec2<R>, 7>,
    n: u32,
}

// P(s) = c Z + K(s) (Z + c b_y), K(s) = eps2 (1 + i g) + eta s, ascending coefficients
fn coefficients(p: Point) -> Poly {
    let w = 1.0 / p.v;
    let z0 = p.mu * p.mu_lat * p.alpha;
    let z1 = p.eps2g * p.mu * w;
    let z2 = p.eps2g * p.kappa * p.j + p.mu * p.mu_lat * w * w;
    let z3 = p.kappa * (p.mu_lat * p.j + p.mu) * w;
    let z4 = p.kappa * p.kappa * p.j;
    let half = p.rho_b * 0.5;
    let r = array<R, 7>(0.0, 0.0, half * z0, half * z1, half * z2, half * z3, half * z4);
    let q = array<R, 7>(z0, z1, z2, z3 + half * p.mu * w, z4 + half * p.kappa * p.j, 0.0, 0.0);
    let kg = p.eps2 * p.g;
    var out: Poly;
    for (var k = 0u; k <= MAXD; k = k + 1u) {
        out.c[k] = vec2<R>(r[k] + p.eps2 * q[k], kg * q[k]);
        if (k > 0u) {
            out.c[k].x = out.c[k].x + p.eta * q[k - 1u];
        }
    }
    var n = MAXD;
    while (n > 0u && out.c[n].x == 0.0 && out.c[n].y == 0.0) {
        n = n - 1u;
    }
    out.n = n;
    return out;
}

fn cnorm1(a: vec2<R>) -> R {
    return abs(a.x) + abs(a.y);
}

struct Horner {
    p: vec2<R>,
    dp: vec2<R>,
}

fn horner(d: ptr<function, Poly>, z: vec2<R>) -> Horner {
    let n = (*d).n;
    var p = (*d).c[n];
    var dp = vec2<R>(0.0, 0.0);
    var k = n;
    while (k > 0u) {
        k = k - 1u;
        dp = cmul(dp, z) + p;
        p = cmul(p, z) + (*d).c[k];
    }
    return Horner(p, dp);
}

// sum |c_k|_1 r^k, the size of P's terms at |z| = r
fn term_size(a: ptr<function, array<R, 7>>, n: u32, r: R) -> R {
    var sc = (*a)[n];
    var k = n;
    while (k > 0u) {
        k = k - 1u;
        sc = sc * r + (*a)[k];
    }
    return sc;
}

fn newton_polygon_start(d: ptr<function, Poly>, z: ptr<function, array<vec2<R>, 6>>) {
    let n = (*d).n;
    var logs: array<f32, 7>;
    var live: array<bool, 7>;
    for (var k = 0u; k <= n; k = k + 1u) {
        let a = cnorm((*d).c[k]);
        live[k] = a > 0.0;
        logs[k] = 0.0;
        if (live[k]) {
            logs[k] = start_log(a);
        }
    }
    var hull: array<u32, 7>;
    var h = 0u;
    for (var k = 0u; k <= n; k = k + 1u) {
        if (!live[k]) {
            continue;
        }
        while (h >= 2u) {
            let a = hull[h - 2u];
            let b = hull[h - 1u];
            let cross = f32(b - a) * (logs[k] - logs[a]) - f32(k - a) * (logs[b] - logs[a]);
            if (cross >= 0.0) {
                h = h - 1u;
            } else {
                break;
            }
        }
        hull[h] = k;
        h = h + 1u;
    }
    var idx = 0u;
    for (var e = 1u; e < h; e = e + 1u) {
        let a = hull[e - 1u];
        let b = hull[e];
        let cnt = b - a;
        let u = exp((logs[a] - logs[b]) / f32(cnt));
        for (var jj = 0u; jj < cnt; jj = jj + 1u) {
            let theta = 6.2831853 * f32(jj) / f32(cnt) + 2.3999632 * f32(idx) + 0.7;
            (*z)[idx] = vec2<R>(R(u * cos(theta)), R(u * sin(theta)));
            idx = idx + 1u;
        }
    }
}

fn aberth(d: ptr<function, Poly>, z: ptr<function, array<vec2<R>, 6>>, iters: u32) -> bool {
    let n = (*d).n;
    var done = array<bool, 6>(false, false, false, false, false, false);
    var a: array<R, 7>;
    for (var k = 0u; k <= n; k = k + 1u) {
        a[k] = cnorm1((*d).c[k]);
    }
    for (var it = 0u; it < iters; it = it + 1u) {
        var all = true;
        for (var i = 0u; i < n; i = i + 1u) {
            if (done[i]) {
                continue;
            }
            let hv = horner(d, (*z)[i]);
            if (cnorm1(hv.p) <= 4.0 * EPS * term_size(&a, n, cnorm1((*z)[i]))) {
                done[i] = true;
                continue;
            }
            all = false;
            let ratio = cdiv(hv.p, hv.dp);
            var sum = vec2<R>(0.0, 0.0);
            for (var k = 0u; k < n; k = k + 1u) {
                if (k != i) {
                    sum = sum + cdiv(vec2<R>(1.0, 0.0), (*z)[i] - (*z)[k]);
                }
            }
            let step = cdiv(ratio, vec2<R>(1.0, 0.0) - cmul(ratio, sum));
            if (!cfinite(step)) {
                return false;
            }
            (*z)[i] = (*z)[i] - step;
            if (cnorm1(step) <= EPS * cnorm1((*z)[i])) {
                done[i] = true;
            }
        }
        if (all) {
            return true;
        }
    }
    for (var i = 0u; i < n; i = i + 1u) {
        if (!done[i]) {
            return false;
        }
    }
    return true;
}

// Newton on all roots in lockstep from the neighbour's values, one root after the
// other and of any degree: the general path (degrees other than 6 and 4)
fn newton(d: ptr<function, Poly>, z: ptr<function, array<vec2<R>, 6>>) -> bool {
    let n = (*d).n;
    var done = array<bool, 6>(false, false, false, false, false, false);
    for (var it = 0u; it < WARM_ITER; it = it + 1u) {
        var all = true;
        for (var i = 0u; i < n; i = i + 1u) {
            if (done[i]) {
                continue;
            }
            let u = newton_update(horner(d, (*z)[i]), (*z)[i]);
            if (u.state == STEP_BAD) {
                return false;
            }
            (*z)[i] = u.z;
            if (u.state == STEP_DONE) {
                done[i] = true;
            } else {
                all = false;
            }
        }
        if (all) {
            return true;
        }
    }
    return false;
}

// Newton's update of one root from P and P' there (the twin's per-root step of
// `newton`): STEP_DONE where P is exactly 0 (z unchanged) or the step is below
// sqrt(eps) |z| (once it is, the next error is below eps |z|), STEP_MORE, or
// STEP_BAD for a step that is not finite.
const STEP_DONE: u32 = 0u;
const STEP_MORE: u32 = 1u;
const STEP_BAD: u32 = 2u;

struct Update {
    z: vec2<R>,
    state: u32,
}

fn newton_update(h: Horner, z: vec2<R>) -> Update {
    if (h.p.x == 0.0 && h.p.y == 0.0) {
        return Update(z, STEP_DONE);
    }
    let step = cdiv(h.p, h.dp);
    if (!cfinite(step)) {
        return Update(z, STEP_BAD);
    }
    let zn = z - step;
    if (cnorm1(step) <= SQRT_EPS * cnorm1(zn)) {
        return Update(zn, STEP_DONE);
    }
    return Update(zn, STEP_MORE);
}

// One step of a Horner chain at z: P and P' advanced by the next coefficient c
// (the step of `horner`: dp = dp z + p, then p = p z + c).
fn horner_step(h: Horner, z: vec2<R>, c: vec2<R>) -> Horner {
    return Horner(cmul(h.p, z) + c, cmul(h.dp, z) + h.p);
}

// Newton's updates of the roots not yet done from their P and P' (`hs`), as
// `newton`'s inner loop: STEP_BAD (a step not finite) if any, else STEP_DONE
// when every root is done, else STEP_MORE.
fn newton_updates(hs: array<Horner, 6>, z: ptr<function, array<vec2<R>, 6>>, done: ptr<function, array<bool, 6>>, n: u32) -> u32 {
    var all = true;
    for (var i = 0u; i < n; i = i + 1u) {
        if ((*done)[i]) {
            continue;
        }
        let u = newton_update(hs[i], (*z)[i]);
        if (u.state == STEP_BAD) {
            return STEP_BAD;
        }
        (*z)[i] = u.z;
        if (u.state == STEP_DONE) {
            (*done)[i] = true;
        } else {
            all = false;
        }
    }
    return select(STEP_MORE, STEP_DONE, all);
}

// The Horner chains of six roots z advanced together by the next coefficient c:
// six independent chains (ILP), each `horner_step`.
fn chains6(h: array<Horner, 6>, z: array<vec2<R>, 6>, c: vec2<R>) -> array<Horner, 6> {
    return array<Horner, 6>(horner_step(h[0], z[0], c), horner_step(h[1], z[1], c),
                            horner_step(h[2], z[2], c), horner_step(h[3], z[3], c),
                            horner_step(h[4], z[4], c), horner_step(h[5], z[5], c));
}

// `chains6` for the first four roots (the others' chains stay as they are).
fn chains4(h: array<Horner, 6>, z: array<vec2<R>, 6>, c: vec2<R>) -> array<Horner, 6> {
    return array<Horner, 6>(horner_step(h[0], z[0], c), horner_step(h[1], z[1], c),
                            horner_step(h[2], z[2], c), horner_step(h[3], z[3], c),
                            h[4], h[5]);
}

// `newton` for degree 6 (the usual case), written for ILP: per iteration the
// Horner chains of the six roots advance together, coefficient after
// coefficient (as `newton` in the twin interleaves them; unrolled, every index a
// constant), then each root not yet done takes its update. Each root's
// arithmetic is `horner`'s and `newton_update`'s, in the same order, so the
// roots are `newton`'s, bit for bit.
fn newton6(d: ptr<function, Poly>, z: ptr<function, array<vec2<R>, 6>>) -> bool {
    var done = array<bool, 6>(false, false, false, false, false, false);
    let c = (*d).c;
    let h6 = Horner(c[6], vec2<R>(0.0, 0.0));
    for (var it = 0u; it < WARM_ITER; it = it + 1u) {
        let zs = *z;
        var h = array<Horner, 6>(h6, h6, h6, h6, h6, h6);
        h = chains6(h, zs, c[5]);
        h = chains6(h, zs, c[4]);
        h = chains6(h, zs, c[3]);
        h = chains6(h, zs, c[2]);
        h = chains6(h, zs, c[1]);
        h = chains6(h, zs, c[0]);
        let state = newton_updates(h, z, &done, 6u);
        if (state != STEP_MORE) {
            return state == STEP_DONE;
        }
    }
    return false;
}

// `newton6` for degree 4 (kappa = 0 with a damper): four chains.
fn newton4(d: ptr<function, Poly>, z: ptr<function, array<vec2<R>, 6>>) -> bool {
    var done = array<bool, 6>(false, false, false, false, false, false);
    let c = (*d).c;
    let h4 = Horner(c[4], vec2<R>(0.0, 0.0));
    for (var it = 0u; it < WARM_ITER; it = it + 1u) {
        let zs = *z;
        var h = array<Horner, 6>(h4, h4, h4, h4, h4, h4);
        h = chains4(h, zs, c[3]);
        h = chains4(h, zs, c[2]);
        h = chains4(h, zs, c[1]);
        h = chains4(h, zs, c[0]);
        let state = newton_updates(h, z, &done, 4u);
        if (state != STEP_MORE) {
            return state == STEP_DONE;
        }
    }
    return false;
}

fn vieta_ok(d: ptr<function, Poly>, z: ptr<function, array<vec2<R>, 6>>) -> bool {
    let n = (*d).n;
    let tol = SQRT_EPS * 10.0;
    var sum = vec2<R>(0.0, 0.0);
    var size: R = 0.0;
    var prod = vec2<R>(1.0, 0.0);
    for (var i = 0u; i < n; i = i + 1u) {
        sum = sum + (*z)[i];
        size = size + cnorm1((*z)[i]);
        prod = cmul(prod, (*z)[i]);
    }
    let want_sum = -cdiv((*d).c[n - 1u], (*d).c[n]);
    var want_prod = cdiv((*d).c[0], (*d).c[n]);
    if (n % 2u == 1u) {
        want_prod = -want_prod;
    }
    if (!cfinite(prod) || !cfinite(want_prod)) {
        return false;
    }
    return cnorm1(sum - want_sum) <= tol * size && cnorm1(prod - want_prod) <= tol * cnorm1(want_prod);
}

// imaginary parts below eps^2 |z| set to zero (no subnormal warm starts)
fn snap_real(z: ptr<function, array<vec2<R>, 6>>, m: u32) {
    for (var i = 0u; i < m; i = i + 1u) {
        if (abs((*z)[i].y) <= EPS * EPS * abs((*z)[i].x)) {
            (*z)[i].y = 0.0;
        }
    }
}

struct PointRoots {
    m: u32,
    zeros: u32,
    ok: bool,
    // whether the warm start held (the run's history of `march_point`)
    held: bool,
}

fn point_roots(c: Poly, z: ptr<function, array<vec2<R>, 6>>, warm_m: u32) -> PointRoots {
    let n = c.n;
    var zeros = 0u;
    while (zeros < n && c.c[zeros].x == 0.0 && c.c[zeros].y == 0.0) {
        zeros = zeros + 1u;
    }
    let m = n - zeros;
    if (m == 0u) {
        return PointRoots(0u, zeros, true, false);
    }
    var d: Poly;
    for (var k = 0u; k <= MAXD; k = k + 1u) {
        d.c[k] = vec2<R>(0.0, 0.0);
    }
    for (var k = 0u; k <= m; k = k + 1u) {
        d.c[k] = c.c[k + zeros];
    }
    d.n = m;
    if (warm_m == m) {
        var trial = *z;
        var held = false;
        if (ILP && m == 6u) {
            held = newton6(&d, &trial);
        } else if (ILP && m == 4u) {
            held = newton4(&d, &trial);
        } else {
            held = newton(&d, &trial);
        }
        if (held && vieta_ok(&d, &trial)) {
            *z = trial;
            snap_real(z, m);
            return PointRoots(m, zeros, true, true);
        }
    }
    newton_polygon_start(&d, z);
    let ok = aberth(&d, z, COLD_ITER) && vieta_ok(&d, z);
    snap_real(z, m);
    return PointRoots(m, zeros, ok, false);
}

// (Re s)^2 / |s|^2: only the order matters
fn obliquity(s: vec2<R>) -> R {
    let r2 = dot(s, s);
    if (r2 == 0.0) {
        return 1.0;
    }
    return s.x * s.x / r2;
}

// |Re s| above the first-order error bound of the root, 16 m eps sum|c_k||s|^k / |P'(s)|
fn sign_settled(c: ptr<function, Poly>, zeros: u32, m: u32, s: vec2<R>) -> bool {
    var p = (*c).c[zeros + m];
    var dp = vec2<R>(0.0, 0.0);
    let r = cnorm1(s);
    var size = cnorm1((*c).c[zeros + m]);
    var k = m;
    while (k > 0u) {
        k = k - 1u;
        dp = cmul(dp, s) + p;
        p = cmul(p, s) + (*c).c[zeros + k];
        size = size * r + cnorm1((*c).c[zeros + k]);
    }
    let gamma = 16.0 * R(m) * EPS;
    return abs(s.x) * cnorm1(dp) > gamma * size;
}

struct StaticRoot {
    // 0: none, 1: divergent (root in x), 2: failed
    kind: u32,
    x: R,
}

// The zero-frequency rule (twin of static_divergence in src/cpu/stability.rs; README,
// "How it computes"): at zero frequency the loss-factor law gives K = eps2, so the
// non-oscillatory modes are the real roots of the real polynomial P0 (g = 0). Only
// a positive real root (a divergence) is looked for, and only where P0's
// coefficients change sign (Descartes), i.e. alpha < 0.
fn static_divergence(p: Point, real_tol: R) -> StaticRoot {
    var p0 = p;
    p0.g = 0.0;
    var c = coefficients(p0);
    let n = c.n;
    var zeros = 0u;
    while (zeros < n && c.c[zeros].x == 0.0 && c.c[zeros].y == 0.0) {
        zeros = zeros + 1u;
    }
    let m = n - zeros;
    var neg = false;
    var pos = false;
    for (var k = zeros; k <= n; k = k + 1u) {
        neg = neg || c.c[k].x < 0.0;
        pos = pos || c.c[k].x > 0.0;
    }
    if (m == 0u || !(neg && pos)) {
        return StaticRoot(0u, 0.0);
    }
    var d: Poly;
    for (var k = 0u; k <= MAXD; k = k + 1u) {
        d.c[k] = vec2<R>(0.0, 0.0);
    }
    for (var k = 0u; k <= m; k = k + 1u) {
        d.c[k] = c.c[k + zeros];
    }
    d.n = m;
    var z: array<vec2<R>, 6>;
    newton_polygon_start(&d, &z);
    if (!(aberth(&d, &z, COLD_ITER) && vieta_ok(&d, &z))) {
        return StaticRoot(2u, 0.0);
    }
    var found = false;
    var best: R = 0.0;
    for (var i = 0u; i < m; i = i + 1u) {
        if (abs(z[i].y) <= real_tol * cnorm1(z[i]) && z[i].x > 0.0) {
            if (!found || z[i].x > best) {
                best = z[i].x;
                found = true;
            }
        }
    }
    if (!found) {
        return StaticRoot(0u, 0.0);
    }
    if (sign_settled(&c, zeros, m, vec2<R>(best, 0.0))) {
        return StaticRoot(1u, best);
    }
    return StaticRoot(2u, 0.0);
}

fn classify(p: Point, c: ptr<function, Poly>, z: ptr<function, array<vec2<R>, 6>>, m: u32, zeros: u32) -> vec4<R> {
    let real_poly = p.g == 0.0 || p.eps2 == 0.0;
    let real_tol = REAL_TOL;
    let k0 = vec2<R>(p.eps2, p.eps2 * p.g);
    let half = p.rho_b * 0.5;
    let none = 1000u;
    var best = array<u32, 2>(none, none);
    var best_o = array<R, 2>(1.0, 1.0);
    var s = *z;
    var max_g: R = ABSENT;
    var max_f: R = 0.0;
    var top = none;
    // an exact zero root is a static mode of growth 0 for any g (zero-frequency rule)
    if (zeros > 0u) {
        max_g = 0.0;
    }
    for (var i = 0u; i < m; i = i + 1u) {
        var keep = false;
        if (real_poly) {
            if (abs(s[i].y) <= real_tol * cnorm1(s[i])) {
                s[i].y = 0.0;
            }
            keep = s[i].y >= 0.0;
        } else {
            keep = s[i].y > 0.0;
        }
        if (!keep) {
            continue;
        }
        if (s[i].x > max_g) {
            max_g = s[i].x;
            max_f = s[i].y;
            top = i;
        }
        if (s[i].y == 0.0) {
            continue;
        }
        let o = obliquity(s[i]);
        if (best[0] == none || o < best_o[0]) {
            best[1] = best[0];
            best_o[1] = best_o[0];
            best[0] = i;
            best_o[0] = o;
        } else if (best[1] == none || o < best_o[1]) {
            best[1] = i;
            best_o[1] = o;
        }
    }
    var body: R = ABSENT;
    var wheel: R = ABSENT;
    for (var b = 0u; b < 2u; b = b + 1u) {
        let i = best[b];
        if (i == none) {
            continue;
        }
        // K(s) = eps2 (1 + i g) + eta s at this root
        let k = k0 + s[i] * p.eta;
        let ck = cmul(s[i], s[i]) * half + k;
        // |psi_b/psi_w| = |K| / |c + K| >= 1
        if (dot(k, k) >= dot(ck, ck)) {
            body = max(body, s[i].x);
        } else {
            wheel = max(wheel, s[i].x);
        }
    }
    // the signs reported must be settled at this precision
    // (the largest growth rate is usually one of the constituents': each root once)
    var failed = false;
    let check = array<u32, 3>(best[0], best[1], top);
    for (var q = 0u; q < 3u; q = q + 1u) {
        let i = check[q];
        if (i == none || (q == 2u && (i == best[0] || i == best[1]))) {
            continue;
        }
        if (!sign_settled(c, zeros, m, s[i])) {
            failed = true;
        }
    }
    // Re P = P0 term by term, so the Descartes test costs nothing where it fails
    var neg = false;
    var pos = false;
    for (var k = zeros; k <= zeros + m; k = k + 1u) {
        neg = neg || (*c).c[k].x < 0.0;
        pos = pos || (*c).c[k].x > 0.0;
    }
    if (!real_poly && neg && pos) {
        let sd = static_divergence(p, real_tol);
        if (sd.kind == 2u) {
            failed = true;
        } else if (sd.kind == 1u && sd.x > max_g) {
            max_g = sd.x;
            max_f = 0.0;
        }
    }
    if (max_g == ABSENT || failed) {
        max_g = FAILED;
    }
    return vec4<R>(max_g, max_f, body, wheel);
}

// A run: RUN consecutive points of one row of one group's slot, which `main` and
// `main_compact` march along x (warm starts from the previous point).
struct Run {
    slot: u32,
    iy: u32,
    ix0: u32,
    end: u32,
}

// Runs in the dispatch: per slot (group), rows x runs per row.
fn run_count() -> u32 {
    let runs_per_row = (params.nx + RUN - 1u) / RUN;
    return runs_per_row * params.ny * params.n_groups;
}

// Run r (r < run_count()).
fn run_of(r: u32) -> Run {
    let runs_per_row = (params.nx + RUN - 1u) / RUN;
    let per_slot = runs_per_row * params.ny;
    let rem = r % per_slot;
    let ix0 = (rem % runs_per_row) * RUN;
    return Run(r / per_slot, rem / runs_per_row, ix0, min(ix0 + RUN, params.nx));
}

// The parameters of a run's row: the fixed values, the slot's group (rho_b) and
// the row's y value; x is set per point.
fn run_point(run: Run) -> Point {
    var p = Point(params.alpha, params.rho_b0, params.j, params.mu, params.mu_lat,
                  params.eps2, params.eps2g, params.g, params.kappa, params.eta, params.v);
    if (run.slot == 1u) {
        p.rho_b = params.rho_b1;
    }
    if (params.y_param != P_NONE) {
        set_param(&p, params.y_param, ys[run.iy]);
    }
    return p;
}

// The state a run carries from point to point (twin: the locals of
// `stability_run` in src/cpu/stability.rs): the roots, the previous point's roots,
// how many roots z holds (NO_WARM: start cold) and `history`, the consecutive
// points whose roots are in the same order (2: predict linearly).
struct March {
    z: array<vec2<R>, 6>,
    z_prev: array<vec2<R>, 6>,
    warm_m: u32,
    history: u32,
}

fn march_start() -> March {
    var st: March;
    st.warm_m = NO_WARM;
    st.history = 0u;
    return st;
}

// One point of a run, x its x value: the roots, warm from the previous point's
// (predicted linearly from the two previous points once two warm points are in
// the same order, as the twin's `stability_run`), and the four outputs, or
// FAILED where the roots failed their checks.
fn march_point(p: ptr<function, Point>, st: ptr<function, March>, x: R) -> vec4<R> {
    set_param(p, params.x_param, x);
    var c = coefficients(*p);
    let last = (*st).z;
    if ((*st).history >= 2u) {
        for (var i = 0u; i < MAXD; i = i + 1u) {
            (*st).z[i] = (*st).z[i] + ((*st).z[i] - (*st).z_prev[i]);
        }
    }
    var z = (*st).z;
    let pr = point_roots(c, &z, (*st).warm_m);
    (*st).z = z;
    if (!pr.ok) {
        (*st).warm_m = NO_WARM;
        (*st).history = 0u;
        return vec4<R>(FAILED, 0.0, ABSENT, ABSENT);
    }
    let o = classify(*p, &c, &z, pr.m, pr.zeros);
    if (pr.held && (*st).warm_m == pr.m) {
        (*st).history = min((*st).history + 1u, 2u);
    } else {
        (*st).history = 1u;
    }
    (*st).warm_m = pr.m;
    (*st).z_prev = last;
    return o;
}

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let r = gid.x + gid.y * nwg.x * WORKGROUP;
    if (r >= run_count()) {
        return;
    }
    let run = run_of(r);
    var p = run_point(run);
    var st = march_start();
    let base = (run.slot * params.ny + run.iy) * params.nx;
    for (var ix = run.ix0; ix < run.end; ix = ix + 1u) {
        out[base + ix] = vec4<f32>(march_point(&p, &st, xs[ix]));
    }
}

// The label byte of one point's outputs (twin of `label_byte` in src/kernel.rs):
// LABEL_FAILED alone where the roots failed their checks; else which constituent
// the largest growth rate is (LABEL_BODY_TOP, LABEL_WHEEL_TOP or neither, as the
// `label` layer decides), which constituents are present and which are unstable.
fn label_byte(o: vec4<f32>) -> u32 {
    if (!(finite32(o.x) && o.x < 0.5 * FAILED)) {
        return LABEL_FAILED;
    }
    var b = 0u;
    if (o.x == o.z) {
        b = LABEL_BODY_TOP;
    } else if (o.x == o.w) {
        b = LABEL_WHEEL_TOP;
    }
    if (o.z != ABSENT) {
        b = b | LABEL_BODY;
        if (o.z > 0.0) {
            b = b | LABEL_BODY_UNSTABLE;
        }
    }
    if (o.w != ABSENT) {
        b = b | LABEL_WHEEL;
        if (o.w > 0.0) {
            b = b | LABEL_WHEEL_UNSTABLE;
        }
    }
    return b;
}

// `main` with compact output: the same runs, the same points, and per run r the
// COMPACT_BLOCK (RUN 5 / 16) vec4 at COMPACT_BLOCK r: the RUN largest growth
// rates, four per vec4, then the RUN label bytes (four per word, sixteen per
// vec4, the first point in the lowest byte). The host (`crate::gpu`) puts them
// back in point order.
@compute @workgroup_size(64)
fn main_compact(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) nwg: vec3<u32>) {
    let r = gid.x + gid.y * nwg.x * WORKGROUP;
    if (r >= run_count()) {
        return;
    }
    let run = run_of(r);
    var p = run_point(run);
    var st = march_start();
    var growth: array<f32, RUN>;
    var labels: array<u32, RUN>;
    for (var ix = run.ix0; ix < run.end; ix = ix + 1u) {
        let o = march_point(&p, &st, xs[ix]);
        growth[ix - run.ix0] = f32(o.x);
        labels[ix - run.ix0] = label_byte(vec4<f32>(o));
    }
    let w = r * COMPACT_BLOCK;
    for (var q = 0u; q < RUN / 4u; q = q + 1u) {
        let k = 4u * q;
        out[w + q] = vec4<f32>(growth[k], growth[k + 1u], growth[k + 2u], growth[k + 3u]);
    }
    // label bytes are at most 0x80 or 0x3f: the words are never an f32 infinity or NaN
    for (var v = 0u; v < RUN / 16u; v = v + 1u) {
        var words: vec4<u32>;
        for (var q = 0u; q < 4u; q = q + 1u) {
            let k = 16u * v + 4u * q;
            words[q] = labels[k] | (labels[k + 1u] << 8u) | (labels[k + 2u] << 16u) | (labels[k + 3u] << 24u);
        }
        out[w + RUN / 4u + v] = bitcast<vec4<f32>>(words);
    }
}
