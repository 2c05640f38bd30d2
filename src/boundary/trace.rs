//! Streaming marching squares: the sign changes of one scalar field of one
//! slice, row by row, joined into ordered edge chains (unstable side on the left).

use crate::kernel::OutPoint;
use std::collections::{BTreeMap, HashMap};

/// A grid edge: horizontal (varying x) joins (ix, iy)-(ix+1, iy); vertical joins
/// (ix, iy)-(ix, iy+1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Edge {
    pub iy: u32,
    pub ix: u32,
    pub vertical: bool,
}

/// Streaming marching squares over one scalar field of one slice.
pub struct Tracer {
    nx: usize,
    prev: Option<(usize, Vec<f32>)>,
    /// from-edge -> to-edge, unstable on the left of travel
    next: BTreeMap<Edge, Edge>,
    /// values at the two ends of each crossed edge (lower index first)
    ends: HashMap<Edge, (f32, f32)>,
}

/// Value used for a constituent that is absent at a grid point: stable.
pub(super) const ABSENT_F: f32 = OutPoint::ABSENT;

#[inline]
fn positive(v: f32) -> bool {
    v > 0.0
}

impl Tracer {
    pub fn new(nx: usize) -> Tracer {
        Tracer {
            nx,
            prev: None,
            next: BTreeMap::new(),
            ends: HashMap::new(),
        }
    }

    /// Feeds row `iy` (rows must come in order, 0 first).
    pub fn push_row(&mut self, iy: usize, row: &[f32]) {
        debug_assert_eq!(row.len(), self.nx);
        if let Some((py, prev)) = self.prev.take() {
            debug_assert_eq!(py + 1, iy);
            self.cells(py, &prev, row);
        }
        // horizontal edges of this row
        self.prev = Some((iy, row.to_vec()));
    }

    fn cells(&mut self, py: usize, lo: &[f32], hi: &[f32]) {
        let (y0, y1) = (py as u32, py as u32 + 1);
        for i in 0..self.nx - 1 {
            // corners counter-clockwise: a (i, py), b (i+1, py), c (i+1, py+1), d (i, py+1)
            let v = [lo[i], lo[i + 1], hi[i + 1], hi[i]];
            let s = v.map(positive);
            if s.iter().all(|&x| x) || s.iter().all(|&x| !x) {
                continue;
            }
            let i32_ = i as u32;
            // edges counter-clockwise: bottom a->b, right b->c, top c->d, left d->a
            let edges = [
                Edge {
                    iy: y0,
                    ix: i32_,
                    vertical: false,
                },
                Edge {
                    iy: y0,
                    ix: i32_ + 1,
                    vertical: true,
                },
                Edge {
                    iy: y1,
                    ix: i32_,
                    vertical: false,
                },
                Edge {
                    iy: y0,
                    ix: i32_,
                    vertical: true,
                },
            ];
            // (edge, starts here) for each crossing, counter-clockwise; a segment
            // starts where the walk goes from unstable to stable
            let mut crossings: [(usize, bool); 4] = [(0, false); 4];
            let mut n = 0;
            for k in 0..4 {
                let (p, q) = (s[k], s[(k + 1) % 4]);
                if p != q {
                    crossings[n] = (k, p);
                    n += 1;
                    // lower-index end first: bottom a,b; right b,c; top d,c; left a,d
                    let pair = match k {
                        0 => (v[0], v[1]),
                        1 => (v[1], v[2]),
                        2 => (v[3], v[2]),
                        _ => (v[0], v[3]),
                    };
                    self.ends.insert(edges[k], pair);
                }
            }
            // saddle: the centre decides whether the unstable corners connect
            let centre_positive = if n == 4 {
                let clamp = |x: f32| if x == ABSENT_F { -f32::MAX / 8.0 } else { x };
                positive(0.25 * (clamp(v[0]) + clamp(v[1]) + clamp(v[2]) + clamp(v[3])))
            } else {
                true
            };
            for c in 0..n {
                let (k, starts) = crossings[c];
                if !starts {
                    continue;
                }
                let partner = if centre_positive {
                    crossings[(c + 1) % n].0
                } else {
                    crossings[(c + n - 1) % n].0
                };
                self.next.insert(edges[k], edges[partner]);
            }
        }
    }

    /// Links the segments into polylines of edges; a closed curve repeats its first
    /// edge at the end. Deterministic order.
    pub fn finish(self) -> (Vec<Vec<Edge>>, HashMap<Edge, (f32, f32)>) {
        let mut next = self.next;
        let has_incoming: std::collections::HashSet<Edge> = next.values().copied().collect();
        let mut lines = Vec::new();
        // open curves start on an edge nothing leads into (the grid's border)
        let starts: Vec<Edge> = next
            .keys()
            .copied()
            .filter(|e| !has_incoming.contains(e))
            .collect();
        // follows the segments from edge s, consuming them
        let walk = |next: &mut BTreeMap<Edge, Edge>, s: Edge| {
            let mut line = vec![s];
            let mut e = s;
            while let Some(n) = next.remove(&e) {
                line.push(n);
                e = n;
            }
            line
        };
        for s in starts {
            lines.push(walk(&mut next, s));
        }
        // what is left is closed
        while let Some((&s, _)) = next.iter().next() {
            lines.push(walk(&mut next, s));
        }
        (lines, self.ends)
    }
}
