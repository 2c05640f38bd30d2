//! The general kernel's tables for a map request (see [`crate::general::kernel`]).

use super::{set, GeneralMap, Target};
use crate::error::Result;
use crate::general::kernel::{self, Cluster, Tables};

impl GeneralMap {
    /// The members and elements one axis changes (None for speed); `x` of a member
    /// moves the elements attached to it too.
    fn items(&self, t: &Target) -> Option<(Vec<bool>, Vec<bool>)> {
        let v = &self.vehicle;
        let mut members = vec![false; v.members.len()];
        let mut elements = vec![false; v.elements.len()];
        match t {
            Target::Speed => return None,
            Target::Member(list, k) => {
                for &i in list {
                    members[i] = true;
                    if *k == "x" {
                        for (ei, e) in v.elements.iter().enumerate() {
                            if e.a == i || e.b == Some(i) {
                                elements[ei] = true;
                            }
                        }
                    }
                }
            }
            Target::Element(list, _) => {
                for &i in list {
                    elements[i] = true;
                }
            }
        }
        Some((members, elements))
    }

    /// The kernel's tables in f64 (see [`crate::general::kernel`]), or why the kernel cannot
    /// take this map (then the f64 reference runs).
    pub fn kernel_tables(&self) -> Result<std::result::Result<Tables<f64>, String>> {
        let v = &self.vehicle;
        let n = v.dof();
        if n > kernel::MAX_DOF {
            return Ok(Err(format!(
                "vehicle {} has {n} degrees of freedom, the general kernel at most {}",
                v.name,
                kernel::MAX_DOF
            )));
        }
        let loss_axis = self
            .axes
            .iter()
            .any(|a| matches!(a.target, Target::Element(_, "loss_factor")) && a.end > 0.0);
        if v.hysteretic() || loss_axis {
            return Ok(Err(format!(
                "vehicle {} has loss factors (a complex state matrix), which the general kernel does not take",
                v.name
            )));
        }
        let mut counts = [1usize; 3];
        for (k, a) in self.axes.iter().enumerate() {
            counts[k] = a.count;
        }
        // clusters: axes whose members or elements overlap share one table
        let items: Vec<Option<(Vec<bool>, Vec<bool>)>> =
            self.axes.iter().map(|a| self.items(&a.target)).collect();
        let overlap = |a: &(Vec<bool>, Vec<bool>), b: &(Vec<bool>, Vec<bool>)| {
            a.0.iter().zip(&b.0).any(|(x, y)| *x && *y)
                || a.1.iter().zip(&b.1).any(|(x, y)| *x && *y)
        };
        let mut groups: Vec<Vec<usize>> = Vec::new();
        for k in 0..self.axes.len() {
            let Some(ik) = &items[k] else { continue };
            let hit: Vec<usize> = (0..groups.len())
                .filter(|&g| {
                    groups[g]
                        .iter()
                        .any(|&j| overlap(ik, items[j].as_ref().expect("non-speed")))
                })
                .collect();
            let mut merged = vec![k];
            for &g in hit.iter().rev() {
                merged.extend(groups.remove(g));
            }
            merged.sort_unstable();
            groups.push(merged);
        }
        let block = n + 3 * n * n;
        let configs: usize = 1 + groups
            .iter()
            .map(|g| g.iter().map(|&k| counts[k]).product::<usize>())
            .sum::<usize>();
        if configs.saturating_mul(block) > kernel::MAX_TABLE {
            return Ok(Err(format!(
                "the general kernel's tables for this grid would hold {configs} blocks of {block} values (axes on the same members or elements multiply), more than {}",
                kernel::MAX_TABLE
            )));
        }
        let mut data = vec![0.0; configs * block];
        let mut clusters = Vec::new();
        // base: everything no axis changes
        let (mut bm, mut be) = (vec![true; v.members.len()], vec![true; v.elements.len()]);
        for it in items.iter().flatten() {
            for (x, y) in bm.iter_mut().zip(&it.0) {
                *x &= !*y;
            }
            for (x, y) in be.iter_mut().zip(&it.1) {
                *x &= !*y;
            }
        }
        kernel::contribute(v, &bm, &be, &mut data[..block]);
        clusters.push(Cluster {
            offset: 0,
            strides: [0; 3],
        });
        let mut offset = block;
        for g in &groups {
            let (mut gm, mut ge) = (vec![false; v.members.len()], vec![false; v.elements.len()]);
            let mut strides = [0usize; 3];
            let mut stride = 1;
            for &k in g {
                let it = items[k].as_ref().expect("non-speed");
                for (x, y) in gm.iter_mut().zip(&it.0) {
                    *x |= *y;
                }
                for (x, y) in ge.iter_mut().zip(&it.1) {
                    *x |= *y;
                }
                strides[k] = stride;
                stride *= counts[k];
            }
            for c in 0..stride {
                let mut w = v.clone();
                for &k in g {
                    let a = &self.axes[k];
                    set(
                        &mut w,
                        &a.target,
                        a.value((c / strides[k]) % a.count),
                        &a.name,
                    )?;
                }
                let at = offset + c * block;
                kernel::contribute(&w, &gm, &ge, &mut data[at..at + block]);
            }
            clusters.push(Cluster { offset, strides });
            offset += stride * block;
        }
        let speed_axis = self.axes.iter().position(|a| a.target == Target::Speed);
        let inv_speed = match speed_axis {
            Some(k) => (0..self.axes[k].count)
                .map(|i| 1.0 / self.speed_to_file_units(self.axes[k].value(i)))
                .collect(),
            None => {
                let s = self
                    .fixed
                    .iter()
                    .find(|f| f.1 == Target::Speed)
                    .map(|f| f.2)
                    .unwrap_or(f64::NAN);
                vec![1.0 / self.speed_to_file_units(s)]
            }
        };
        Ok(Ok(Tables {
            n,
            counts,
            clusters,
            data,
            speed_axis,
            inv_speed,
        }))
    }
}
