// The general-vehicle kernel (issue #13 item 4; docs/GENERAL_MODEL.md): one
// invocation per grid point assembles the real first-order state matrix of a vehicle
// of members and elements from the cluster tables and computes all its eigenvalues
// by balancing, Hessenberg reduction (elmhes) and Francis double-shift QR (EISPACK
// hqr), in f32. Function for function the CPU twin src/general/kernel.rs (see there
// for the table layout and the status rule).

struct Params {
    n: u32,          // degrees of freedom
    block: u32,      // n + 3 n^2 values per block: [mass | C_visc | C_creep | K]
    nx: u32,
    ny: u32,
    nz: u32,
    speed_axis: u32, // 0, 1, 2, or 3 for a fixed speed (inv_speed[0])
    n_clusters: u32, // base cluster first, at most 4
    first: u32,      // first point of this dispatch
    count: u32,      // points of this dispatch
    pad0: u32,
    pad1: u32,
    pad2: u32,
    offsets: vec4<u32>,
    sx: vec4<u32>,
    sy: vec4<u32>,
    sz: vec4<u32>,
}

@group(0) @binding(0) var<uniform> P: Params;
@group(0) @binding(1) var<storage, read> table: array<f32>;
@group(0) @binding(2) var<storage, read> inv_speed: array<f32>;
// per point: largest growth, unstable count, status (0 settled, 1 unsettled, 2 failed), tol
@group(0) @binding(3) var<storage, read_write> outp: array<vec4<f32>>;

const MAX_DOF: u32 = 20u;
const LDA: u32 = 40u;
const EPS: f32 = 1.1920929e-7;
const TOL_FACTOR: f32 = 16.0;
const MAX_ITS: i32 = 30;

var<private> A: array<f32, 1600>;
var<private> wr: array<f32, 40>;
var<private> wi: array<f32, 40>;
var<private> mass: array<f32, 20>;
var<private> lu: array<f32, 400>;
var<private> inertial: array<u32, 20>;
var<private> firsto: array<u32, 20>;
var<private> starts: array<u32, 4>;

fn finite(x: f32) -> bool {
    return (bitcast<u32>(x) & 0x7f800000u) != 0x7f800000u;
}

fn sgn(a: f32, b: f32) -> f32 {
    if (b >= 0.0) { return abs(a); }
    return -abs(a);
}

// block starts of the clusters and 1/V (twin: locate)
fn locate(ix: u32, iy: u32, iz: u32) -> f32 {
    for (var c = 0u; c < P.n_clusters; c++) {
        starts[c] = P.offsets[c] + (ix * P.sx[c] + iy * P.sy[c] + iz * P.sz[c]) * P.block;
    }
    if (P.speed_axis == 0u) { return inv_speed[ix]; }
    if (P.speed_axis == 1u) { return inv_speed[iy]; }
    if (P.speed_axis == 2u) { return inv_speed[iz]; }
    return inv_speed[0];
}

fn entry(at: u32) -> f32 {
    var s = 0.0;
    for (var c = 0u; c < P.n_clusters; c++) {
        s += table[starts[c] + at];
    }
    return s;
}

fn damping(inv_v: f32, i: u32, j: u32) -> f32 {
    let n = P.n;
    return entry(n + i * n + j) + entry(n + n * n + i * n + j) * inv_v;
}

fn stiffness(i: u32, j: u32) -> f32 {
    let n = P.n;
    return entry(n + 2u * n * n + i * n + j);
}

// the real first-order state matrix (twin: state_matrix); 0 where C_zz is singular
// or a value is not finite
fn state_matrix(inv_v: f32) -> u32 {
    let n = P.n;
    var nn = 0u;
    var nz = 0u;
    for (var i = 0u; i < n; i++) {
        let m = entry(i);
        mass[i] = m;
        if (m > 0.0) {
            inertial[nn] = i;
            nn++;
        } else {
            firsto[nz] = i;
            nz++;
        }
    }
    let s = 2u * nn + nz;
    for (var i = 0u; i < s * LDA; i++) {
        A[i] = 0.0;
    }
    for (var i = 0u; i < nn; i++) {
        A[i * LDA + nn + i] = 1.0;
    }
    if (nz > 0u) {
        var scale = 0.0;
        for (var r = 0u; r < nz; r++) {
            let zi = firsto[r];
            for (var c = 0u; c < nn; c++) {
                let nj = inertial[c];
                A[(2u * nn + r) * LDA + c] = stiffness(zi, nj);
                A[(2u * nn + r) * LDA + nn + c] = damping(inv_v, zi, nj);
            }
            for (var c = 0u; c < nz; c++) {
                A[(2u * nn + r) * LDA + 2u * nn + c] = stiffness(zi, firsto[c]);
                let d = damping(inv_v, zi, firsto[c]);
                lu[r * MAX_DOF + c] = d;
                scale = max(scale, abs(d));
            }
        }
        for (var col = 0u; col < nz; col++) {
            var piv = col;
            for (var r = col + 1u; r < nz; r++) {
                if (abs(lu[r * MAX_DOF + col]) > abs(lu[piv * MAX_DOF + col])) {
                    piv = r;
                }
            }
            let p = lu[piv * MAX_DOF + col];
            if (!(abs(p) > 1e3 * EPS * scale)) {
                return 0u;
            }
            if (piv != col) {
                for (var c = 0u; c < nz; c++) {
                    let tmp = lu[piv * MAX_DOF + c];
                    lu[piv * MAX_DOF + c] = lu[col * MAX_DOF + c];
                    lu[col * MAX_DOF + c] = tmp;
                }
                for (var c = 0u; c < s; c++) {
                    let tmp = A[(2u * nn + piv) * LDA + c];
                    A[(2u * nn + piv) * LDA + c] = A[(2u * nn + col) * LDA + c];
                    A[(2u * nn + col) * LDA + c] = tmp;
                }
            }
            for (var r = 0u; r < nz; r++) {
                if (r == col) { continue; }
                let f = lu[r * MAX_DOF + col] / p;
                if (f == 0.0) { continue; }
                for (var c = col; c < nz; c++) {
                    lu[r * MAX_DOF + c] -= f * lu[col * MAX_DOF + c];
                }
                for (var c = 0u; c < s; c++) {
                    A[(2u * nn + r) * LDA + c] -= f * A[(2u * nn + col) * LDA + c];
                }
            }
        }
        for (var r = 0u; r < nz; r++) {
            let p = lu[r * MAX_DOF + r];
            for (var c = 0u; c < s; c++) {
                A[(2u * nn + r) * LDA + c] = -(A[(2u * nn + r) * LDA + c] / p);
            }
        }
    }
    for (var r = 0u; r < nn; r++) {
        let ni = inertial[r];
        let minv = 1.0 / mass[ni];
        for (var c = 0u; c < s; c++) {
            var val = 0.0;
            if (c < nn) {
                val = stiffness(ni, inertial[c]);
            } else if (c < 2u * nn) {
                val = damping(inv_v, ni, inertial[c - nn]);
            } else {
                val = stiffness(ni, firsto[c - 2u * nn]);
            }
            for (var k = 0u; k < nz; k++) {
                val += damping(inv_v, ni, firsto[k]) * A[(2u * nn + k) * LDA + c];
            }
            A[(nn + r) * LDA + c] = -(val * minv);
        }
    }
    for (var i = 0u; i < s; i++) {
        for (var j = 0u; j < s; j++) {
            if (!finite(A[i * LDA + j])) { return 0u; }
        }
    }
    return s;
}

// diagonal balancing by powers of two (twin: balance)
fn balance(s: u32) {
    for (var sweep = 0; sweep < 64; sweep++) {
        var done = true;
        for (var i = 0u; i < s; i++) {
            var c = 0.0;
            var r = 0.0;
            for (var j = 0u; j < s; j++) {
                if (j != i) {
                    c += abs(A[j * LDA + i]);
                    r += abs(A[i * LDA + j]);
                }
            }
            if (!(c > 0.0 && r > 0.0)) { continue; }
            let total = c + r;
            var f = 1.0;
            var g = r / 2.0;
            var guard = 0;
            while (c < g && guard < 200) {
                f = f * 2.0;
                c = c * 4.0;
                guard++;
            }
            g = r * 2.0;
            while (c > g && guard < 400) {
                f = f / 2.0;
                c = c / 4.0;
                guard++;
            }
            if ((c + r) / f < 0.95 * total) {
                done = false;
                let gi = 1.0 / f;
                for (var j = 0u; j < s; j++) {
                    A[i * LDA + j] = A[i * LDA + j] * gi;
                }
                for (var j = 0u; j < s; j++) {
                    A[j * LDA + i] = A[j * LDA + i] * f;
                }
            }
        }
        if (done) { break; }
    }
}

fn frobenius(s: u32) -> f32 {
    var sum = 0.0;
    for (var i = 0u; i < s; i++) {
        for (var j = 0u; j < s; j++) {
            let x = A[i * LDA + j];
            sum += x * x;
        }
    }
    return sqrt(sum);
}

// upper Hessenberg form by stabilised elementary similarities (twin: hessenberg)
fn hessenberg(s: u32) {
    if (s < 3u) { return; }
    for (var m = 1u; m < s - 1u; m++) {
        var x = 0.0;
        var i = m;
        for (var j = m; j < s; j++) {
            if (abs(A[j * LDA + m - 1u]) > abs(x)) {
                x = A[j * LDA + m - 1u];
                i = j;
            }
        }
        if (i != m) {
            for (var j = m - 1u; j < s; j++) {
                let tmp = A[i * LDA + j];
                A[i * LDA + j] = A[m * LDA + j];
                A[m * LDA + j] = tmp;
            }
            for (var j = 0u; j < s; j++) {
                let tmp = A[j * LDA + i];
                A[j * LDA + i] = A[j * LDA + m];
                A[j * LDA + m] = tmp;
            }
        }
        if (x != 0.0) {
            for (var ii = m + 1u; ii < s; ii++) {
                var y = A[ii * LDA + m - 1u];
                if (y != 0.0) {
                    y = y / x;
                    A[ii * LDA + m - 1u] = 0.0;
                    for (var j = m; j < s; j++) {
                        A[ii * LDA + j] -= y * A[m * LDA + j];
                    }
                    for (var j = 0u; j < s; j++) {
                        A[j * LDA + m] += y * A[j * LDA + ii];
                    }
                }
            }
        }
    }
}

fn ix2(i: i32, j: i32) -> u32 {
    return u32(i) * LDA + u32(j);
}

// Francis double-shift QR on the Hessenberg matrix (twin: hqr); false where an
// eigenvalue did not converge in MAX_ITS iterations
fn hqr(s: u32) -> bool {
    var anorm = 0.0;
    for (var i = 0u; i < s; i++) {
        var j0 = 0u;
        if (i > 0u) { j0 = i - 1u; }
        for (var j = j0; j < s; j++) {
            anorm += abs(A[i * LDA + j]);
        }
    }
    var nn = i32(s) - 1;
    var t = 0.0;
    while (nn >= 0) {
        var its = 0;
        loop {
            var l = nn;
            while (l >= 1) {
                var sc = abs(A[ix2(l - 1, l - 1)]) + abs(A[ix2(l, l)]);
                if (sc == 0.0) { sc = anorm; }
                if (abs(A[ix2(l, l - 1)]) <= EPS * sc) {
                    A[ix2(l, l - 1)] = 0.0;
                    break;
                }
                l--;
            }
            var x = A[ix2(nn, nn)];
            if (l == nn) {
                wr[nn] = x + t;
                wi[nn] = 0.0;
                nn -= 1;
                break;
            }
            var y = A[ix2(nn - 1, nn - 1)];
            var w = A[ix2(nn, nn - 1)] * A[ix2(nn - 1, nn)];
            if (l == nn - 1) {
                let p = 0.5 * (y - x);
                let q = p * p + w;
                var z = sqrt(abs(q));
                x += t;
                if (q >= 0.0) {
                    z = p + sgn(z, p);
                    wr[nn - 1] = x + z;
                    wr[nn] = x + z;
                    if (z != 0.0) { wr[nn] = x - w / z; }
                    wi[nn - 1] = 0.0;
                    wi[nn] = 0.0;
                } else {
                    wr[nn - 1] = x + p;
                    wr[nn] = x + p;
                    wi[nn - 1] = -z;
                    wi[nn] = z;
                }
                nn -= 2;
                break;
            }
            if (its == MAX_ITS) { return false; }
            if (its == 10 || its == 20) {
                t += x;
                for (var i = 0; i <= nn; i++) {
                    A[ix2(i, i)] -= x;
                }
                let sc = abs(A[ix2(nn, nn - 1)]) + abs(A[ix2(nn - 1, nn - 2)]);
                x = 0.75 * sc;
                y = x;
                w = -0.4375 * sc * sc;
            }
            its++;
            var m = nn - 2;
            var p = 0.0;
            var q = 0.0;
            var r = 0.0;
            loop {
                let z = A[ix2(m, m)];
                let rr = x - z;
                let ss = y - z;
                p = (rr * ss - w) / A[ix2(m + 1, m)] + A[ix2(m, m + 1)];
                q = A[ix2(m + 1, m + 1)] - z - rr - ss;
                r = A[ix2(m + 2, m + 1)];
                let sc = abs(p) + abs(q) + abs(r);
                p = p / sc;
                q = q / sc;
                r = r / sc;
                if (m == l) { break; }
                let u = abs(A[ix2(m, m - 1)]) * (abs(q) + abs(r));
                let v = abs(p) * (abs(A[ix2(m - 1, m - 1)]) + abs(z) + abs(A[ix2(m + 1, m + 1)]));
                if (u <= EPS * v) { break; }
                m -= 1;
            }
            for (var i = m + 2; i <= nn; i++) {
                A[ix2(i, i - 2)] = 0.0;
                if (i != m + 2) { A[ix2(i, i - 3)] = 0.0; }
            }
            for (var k = m; k < nn; k++) {
                if (k != m) {
                    p = A[ix2(k, k - 1)];
                    q = A[ix2(k + 1, k - 1)];
                    r = 0.0;
                    if (k != nn - 1) { r = A[ix2(k + 2, k - 1)]; }
                    x = abs(p) + abs(q) + abs(r);
                    if (x != 0.0) {
                        p = p / x;
                        q = q / x;
                        r = r / x;
                    }
                }
                let sv = sgn(sqrt(p * p + q * q + r * r), p);
                if (sv != 0.0) {
                    if (k == m) {
                        if (l != m) { A[ix2(k, k - 1)] = -A[ix2(k, k - 1)]; }
                    } else {
                        A[ix2(k, k - 1)] = -(sv * x);
                    }
                    p += sv;
                    x = p / sv;
                    y = q / sv;
                    let z = r / sv;
                    q = q / p;
                    r = r / p;
                    for (var j = k; j <= nn; j++) {
                        var pp = A[ix2(k, j)] + q * A[ix2(k + 1, j)];
                        if (k != nn - 1) {
                            pp += r * A[ix2(k + 2, j)];
                            A[ix2(k + 2, j)] -= pp * z;
                        }
                        A[ix2(k + 1, j)] -= pp * y;
                        A[ix2(k, j)] -= pp * x;
                    }
                    var mmin = k + 3;
                    if (nn < k + 3) { mmin = nn; }
                    for (var i = l; i <= mmin; i++) {
                        var pp = x * A[ix2(i, k)] + y * A[ix2(i, k + 1)];
                        if (k != nn - 1) {
                            pp += z * A[ix2(i, k + 2)];
                            A[ix2(i, k + 2)] -= pp * r;
                        }
                        A[ix2(i, k + 1)] -= pp * q;
                        A[ix2(i, k)] -= pp;
                    }
                }
            }
        }
    }
    return true;
}

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (gid.x >= P.count) { return; }
    let index = P.first + gid.x;
    let ix = index % P.nx;
    let iy = (index / P.nx) % P.ny;
    let iz = index / (P.nx * P.ny);
    let inv_v = locate(ix, iy, iz);
    let failed = vec4<f32>(0.0, 0.0, 2.0, 0.0);
    let s = state_matrix(inv_v);
    if (s == 0u) {
        outp[gid.x] = failed;
        return;
    }
    balance(s);
    let norm = frobenius(s);
    hessenberg(s);
    if (!hqr(s)) {
        outp[gid.x] = failed;
        return;
    }
    let tol = TOL_FACTOR * f32(s) * EPS * norm;
    // classify (twin: classify)
    var growth = -3.4e38;
    var count = 0u;
    var fin = finite(tol);
    for (var i = 0u; i < s; i++) {
        let re = wr[i];
        let im = wi[i];
        fin = fin && finite(re) && finite(im);
        if (re > growth) { growth = re; }
        if (im >= 0.0 && re > tol) { count++; }
    }
    var status = 0.0;
    if (!fin) {
        status = 2.0;
    } else if (abs(growth) <= tol) {
        status = 1.0;
    }
    outp[gid.x] = vec4<f32>(growth, f32(count), status, tol);
}
