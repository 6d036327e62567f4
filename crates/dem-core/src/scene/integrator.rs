//! Stage NewtonIntegrator, first half: kick and drift of the free spheres, wall motion, clump motion.

use super::{
    block_span, finite_nb, interaction::opens_group, interaction::prefetch_rows, team::run_blocks, Partial, Scene,
    Shared,
};
use crate::law::ContactLaw;
use crate::math::{dot, sub};

impl<L: ContactLaw> Scene<L> {
    /// Kick, drift, wall motion, clump motion; fills `partials` with displacement and finiteness.
    pub(super) fn first_half(&mut self) {
        let dt = self.dt_s;
        let n = self.spheres.len();
        if self.kick3.0.len() != 3 * n {
            self.refresh_kick3();
        }
        let (hm3, hi3) = (&self.kick3.0, &self.kick3.1);
        let sp = &mut self.spheres;
        let pos = Shared::new(&mut sp.pos);
        let vel = Shared::new(&mut sp.vel);
        let om = Shared::new(&mut sp.omega);
        let parts = Shared::new(&mut self.partials);
        let force = &sp.force;
        let torque = &sp.torque;
        let at_build = &self.nl.pos_at_build;
        if self.xr.len() != n {
            self.xr.resize(n, [0.0; 4]);
        }
        let xr = Shared::new(&mut self.xr);
        let radius: &[f64] = &sp.radius;
        // On two threads, each group's thread asks early for the cache lines it shares with the other.
        let pf_on = self.split.len() == 3;
        let (remote, gsplit, nbk) = (&self.group_remote, self.group_split, self.partials.len());
        let spacer = self.spacer;
        run_blocks(self.pool.as_ref(), &self.split, |b| {
            let (lo, hi) = block_span(b, n, spacer);
            if pf_on && opens_group(b, gsplit, nbk) {
                // This group's spheres that the other group's contacts read: take their lines for writing now.
                let other = &remote[(b < gsplit) as usize];
                prefetch_rows::<true>(xr.0 as *const u8, 32, 32, other);
            }
            let mut p = Partial::default();
            // Kick and drift as element-wise loops over the block's flattened components (they vectorise; the
            // per-sphere form v + (h / m) f does the same operations on the same values).
            // SAFETY: block b touches only spheres lo..hi and partial b.
            let (x, v, w) = unsafe { (pos.slice(lo, hi), vel.slice(lo, hi), om.slice(lo, hi)) };
            let (x, v, w) = (x.as_flattened_mut(), v.as_flattened_mut(), w.as_flattened_mut());
            let (f, t) = (force[lo..hi].as_flattened(), torque[lo..hi].as_flattened());
            let (hm, hii) = (&hm3[3 * lo..3 * hi], &hi3[3 * lo..3 * hi]);
            let mut bad = false;
            for e in 0..x.len() {
                v[e] += hm[e] * f[e];
                w[e] += hii[e] * t[e];
                x[e] += dt * v[e];
                bad |= !finite_nb(x[e]) | !finite_nb(v[e]);
            }
            // SAFETY: as above.
            for (k, q) in unsafe { xr.slice(lo, hi) }.iter_mut().enumerate() {
                *q = [x[3 * k], x[3 * k + 1], x[3 * k + 2], radius[lo + k]];
            }
            let ab = &at_build[lo..hi];
            // The largest |x - x_build|^2, in four independent running maxima (a single one is a chain of
            // dependent max operations, one per sphere); NaN never wins, as with f64::max.
            let mut m = [0.0f64; 4];
            let d2 = |i: usize| {
                let d = sub([x[3 * i], x[3 * i + 1], x[3 * i + 2]], ab[i]);
                dot(d, d)
            };
            let len = hi - lo;
            let mut i = 0;
            while i + 4 <= len {
                for (q, mq) in m.iter_mut().enumerate() {
                    let v = d2(i + q);
                    *mq = if v > *mq { v } else { *mq };
                }
                i += 4;
            }
            for k in i..len {
                let v = d2(k);
                m[0] = if v > m[0] { v } else { m[0] };
            }
            let (m01, m23) = (if m[1] > m[0] { m[1] } else { m[0] }, if m[3] > m[2] { m[3] } else { m[2] });
            p.max_disp2 = if m23 > m01 { m23 } else { m01 };
            if bad {
                // SAFETY: as above.
                p.nonfinite = (lo..hi)
                    .find(|&i| unsafe {
                        let (x, v) = (pos.at(i), vel.at(i));
                        !(x.iter().all(|c| c.is_finite()) && v.iter().all(|c| c.is_finite()))
                    })
                    .map(|i| i as u32);
            }
            // SAFETY: partial b belongs to block b.
            unsafe { *parts.at(b) = p };
        });
        self.advance_walls(dt);
        self.move_clumps(dt);
    }
}
