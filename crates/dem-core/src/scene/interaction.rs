//! Stage InteractionLoop: the pair kernel over the half list, block by block, contacts evaluated in SIMD lanes.

use super::{block_span, storage::pad_tail, Partial, Shared};
use crate::law::lanes::{cross3, dot3, neg, splat, GeomLanes, L as Lane, L3, LANES};
use crate::law::ContactLaw;
use crate::math::{scale, V3};
use crate::neighbour::NeighbourList;
use crate::particles::Spheres;
use crate::touch_scan;

/// What the pair kernel of one block reads and writes (see [`pair_block`]).
pub(super) struct PairCtx<'a, L: ContactLaw> {
    pub(super) law: &'a L,
    pub(super) sp: &'a Spheres,
    pub(super) nl: &'a NeighbourList,
    pub(super) hist: Shared<L::History>,
    pub(super) pf: Shared<V3>,
    pub(super) pt: Shared<V3>,
    pub(super) act: Shared<bool>,
    pub(super) parts: Shared<Partial>,
    pub(super) own: Shared<[f64; 6]>,
    pub(super) touch: Shared<Vec<[u32; 2]>>,
    pub(super) xr: &'a [[f64; 4]],
    pub(super) slot_owner: &'a [u32],
    pub(super) rev: [Shared<[f64; 6]>; 2],
    pub(super) group_split: usize,
    pub(super) nb: usize,
    pub(super) group_reach: [(usize, usize); 2],
    pub(super) group_remote: &'a [Vec<u32>; 2],
    pub(super) prefetch: bool,
    pub(super) gravity: V3,
    pub(super) dt: f64,
    pub(super) nmat: usize,
    pub(super) n: usize,
    /// First storage index of the spacer block, or `usize::MAX` (see [`block_span`]).
    pub(super) spacer: usize,
}

// SAFETY: the raw pointers are only used on the disjoint indices of one block (see `pair_block`); the rest are
// shared references to `Sync` data.
unsafe impl<L: ContactLaw> Sync for PairCtx<'_, L> {}

/// Whether block `b` is the first its summation group runs (of `nb` blocks, group 1 from `gs`): block 0 for
/// group 0, block `gs` for group 1 (every group runs its blocks in ascending order, [`run_blocks`]).
#[inline(always)]
pub(super) fn opens_group(b: usize, gs: usize, nb: usize) -> bool {
    (b == 0 && gs > 0) || (b == gs && b < nb)
}

/// Prefetches (for writing with `W`) the first and last byte of `size` bytes at `base + stride * k` for each `k`
/// of `idx`: a hint, no effect on results.
#[inline(always)]
pub(super) fn prefetch_rows<const W: bool>(base: *const u8, stride: usize, size: usize, idx: &[u32]) {
    for &k in idx {
        let p = base.wrapping_add(stride * k as usize);
        for q in [p, p.wrapping_add(size - 1)] {
            // SAFETY: prefetches never fault and have no memory effect.
            #[cfg(target_arch = "x86_64")]
            unsafe {
                if W {
                    std::arch::asm!("prefetchw [{0}]", in(reg) q, options(nostack, preserves_flags, readonly));
                } else {
                    std::arch::asm!("prefetcht0 [{0}]", in(reg) q, options(nostack, preserves_flags, readonly));
                }
            }
        }
    }
}

/// Positions, radii, velocities and angular velocities of both spheres of [`LANES`] contacts, by component.
struct KinLanes {
    xi: L3,
    xj: L3,
    ri: Lane,
    rj: Lane,
    vi: L3,
    vj: L3,
    wi: L3,
    wj: L3,
}

/// Loads [`KinLanes`] for owners `is` and partners `js`: where the build targets AVX2 or AVX-512 (four lanes),
/// one vector load per sphere and quantity (the `[x, y, z, r]` record, masked three-component loads of
/// velocity and angular velocity, which read nothing past a vector) and a 4 x 4 transpose, instead of a scalar
/// load and an insert per component and lane; elsewhere component by component. The same values either way.
///
/// # Safety
/// Every index must be < the number of spheres (= `xr.len()`).
#[inline(always)]
unsafe fn load_kin(xr: &[[f64; 4]], sp: &Spheres, is: &[usize; LANES], js: &[usize; LANES]) -> KinLanes {
    #[cfg(all(
        target_arch = "x86_64",
        dem_lanes4,
        any(target_feature = "avx2", all(target_feature = "avx512f", target_feature = "avx512vl"))
    ))]
    // SAFETY: LANES = 4 with AVX2 or AVX-512 VL; indices as the caller promises; the records are 32-byte loads
    // inside the record array, and the three-component loads have the fourth lane masked off (a masked lane
    // reads nothing and cannot fault).
    unsafe {
        use std::arch::x86_64::*;
        /// Columns of four rows.
        #[inline(always)]
        fn tr(r: [__m256d; 4]) -> [Lane; 4] {
            // SAFETY: register shuffles only; `Lane` is `wide::f64x4`, 32 bytes of four f64 like `__m256d`.
            unsafe {
                let (t0, t1) = (_mm256_unpacklo_pd(r[0], r[1]), _mm256_unpackhi_pd(r[0], r[1]));
                let (t2, t3) = (_mm256_unpacklo_pd(r[2], r[3]), _mm256_unpackhi_pd(r[2], r[3]));
                [
                    _mm256_permute2f128_pd::<0x20>(t0, t2),
                    _mm256_permute2f128_pd::<0x20>(t1, t3),
                    _mm256_permute2f128_pd::<0x31>(t0, t2),
                    _mm256_permute2f128_pd::<0x31>(t1, t3),
                ]
                .map(|v| std::mem::transmute::<__m256d, Lane>(v))
            }
        }
        /// x, y, z of a 3-vector and a zero: AVX-512's zero-masked load, else AVX's `vmaskmovpd`.
        #[inline(always)]
        unsafe fn load3(p: *const f64) -> __m256d {
            #[cfg(all(target_feature = "avx512f", target_feature = "avx512vl"))]
            // SAFETY: lanes 0-2 are the caller's three doubles; lane 3 is masked off.
            unsafe {
                _mm256_maskz_loadu_pd(0b0111, p)
            }
            #[cfg(not(all(target_feature = "avx512f", target_feature = "avx512vl")))]
            // SAFETY: as above.
            unsafe {
                _mm256_maskload_pd(p, _mm256_set_epi64x(0, -1, -1, -1))
            }
        }
        let rec = |ix: &[usize; LANES]| tr(ix.map(|i| _mm256_loadu_pd(xr.as_ptr().add(i) as *const f64)));
        let v3 = |a: &[V3], ix: &[usize; LANES]| {
            let c = tr(ix.map(|i| load3(a.as_ptr().add(i) as *const f64)));
            [c[0], c[1], c[2]]
        };
        let (a, b) = (rec(is), rec(js));
        KinLanes {
            xi: [a[0], a[1], a[2]],
            ri: a[3],
            xj: [b[0], b[1], b[2]],
            rj: b[3],
            vi: v3(&sp.vel, is),
            vj: v3(&sp.vel, js),
            wi: v3(&sp.omega, is),
            wj: v3(&sp.omega, js),
        }
    }
    #[cfg(not(all(
        target_arch = "x86_64",
        dem_lanes4,
        any(target_feature = "avx2", all(target_feature = "avx512f", target_feature = "avx512vl"))
    )))]
    // SAFETY: indices as the caller promises.
    unsafe {
        let v3 = |a: &[V3], ix: &[usize; LANES]| -> L3 {
            std::array::from_fn(|q| Lane::new(std::array::from_fn(|l| (*a.get_unchecked(ix[l]))[q])))
        };
        let r = |ix: &[usize; LANES]| Lane::new(std::array::from_fn(|l| (*xr.get_unchecked(ix[l]))[3]));
        KinLanes {
            xi: v3(&sp.pos, is),
            xj: v3(&sp.pos, js),
            ri: r(is),
            rj: r(js),
            vi: v3(&sp.vel, is),
            vj: v3(&sp.vel, js),
            wi: v3(&sp.omega, is),
            wj: v3(&sp.omega, js),
        }
    }
}

/// Stage InteractionLoop of block `b`: the pair kernel over the owners' half-list slots, in two passes. Pass 1
/// tests every slot of the block for touch without a branch (a separated slot only resets its state if it was
/// set) and lists the touching ones in owner and slot order; pass 2 evaluates them [`LANES`] at a time
/// ([`ContactLaw::interact_lanes`], bitwise the same as one at a time) and then, lane by lane in list order,
/// stores each slot's force and sums the owner's side of the gather (gravity, then its own slots in slot
/// order), so no sum depends on the lane grouping or the thread count.
///
/// # Safety
/// Block `b` must be processed by one caller at a time; every slot of an owner in block `b` and every owner
/// in it are touched only here (each slot belongs to one owner).
#[inline(always)]
pub(super) unsafe fn pair_block<L: ContactLaw, const TALLY: bool, const SCATTER: bool>(c: &PairCtx<'_, L>, b: usize) {
    let (lo, hi) = block_span(b, c.n, c.spacer);
    let sp = c.sp;
    let nl = c.nl;
    let torque_on = L::TANGENTIAL || L::ROLLING;
    // SAFETY: scratch list b belongs to block b.
    let buf = unsafe { c.touch.at(b) };
    let (s_lo, s_hi) = (nl.start[lo] as usize, nl.start[hi] as usize);
    // Touching slots from buf[0], stale ones from buf[half]; each list has room for every slot plus one
    // vector store's overhang.
    let half = s_hi - s_lo + touch_scan::OVERHANG;
    if buf.len() < 2 * half {
        // With a free tail, as every array a step writes (`pad_tail`): the blocks' lists are allocated by
        // whichever thread runs a block first, so one member's list may otherwise end where the other's begins.
        buf.reserve_exact(2 * half - buf.len());
        pad_tail(buf);
        buf.resize(2 * half, [0; 2]);
    }
    let (mut nt, mut ns) = (0usize, 0usize);
    let bp = buf.as_mut_ptr();
    let scan = touch_scan::Slots {
        partner: nl.partner.as_ptr(),
        owner: c.slot_owner.as_ptr(),
        xr: c.xr.as_ptr(),
        active: c.act.0,
        touching: bp,
        // SAFETY: half < buf.len().
        stale: unsafe { bp.add(half) },
    };
    for i in lo..hi {
        let g = if sp.inv_mass[i] != 0.0 { scale(c.gravity, sp.mass_kg[i]) } else { [0.0; 3] };
        // SAFETY: owner i belongs to block b.
        unsafe { *c.own.at(i) = [g[0], g[1], g[2], 0.0, 0.0, 0.0] };
    }
    // SAFETY: the slots s_lo..s_hi (owned by block b's spheres) are < start[n] = partner.len() = active.len() =
    // slot_owner.len(); every partner and owner is < n = xr.len() (built so by the collider, checked on
    // checkpoint restore); both lists have room for every slot plus the overhang.
    unsafe { touch_scan::scan(&scan, s_lo, s_hi, &mut nt, &mut ns) };
    // Separated since their last evaluation: zero force, torque and history.
    for &[s, _] in &buf[half..half + ns] {
        // SAFETY: slot s belongs to block b.
        unsafe {
            *c.pf.at(s as usize) = [0.0; 3];
            if torque_on {
                *c.pt.at(s as usize) = [0.0; 3];
            }
            *c.hist.at(s as usize) = L::History::default();
        }
    }
    let mut p = Partial::default();
    let g = (b >= c.group_split) as usize;
    let rev = c.rev[g];
    if SCATTER && opens_group(b, c.group_split, c.nb) {
        // The group's first block: its sums beyond its own spheres (read, not reset, by the other group's
        // gather) start from zero. Written by this thread before its own scatter, so those lines are local
        // when the scatter adds to them.
        let (lo, hi) = c.group_reach[g];
        // SAFETY: only this group's thread writes its sums in this stage; lo..hi is within the spheres.
        unsafe { rev.slice(lo, hi) }.fill([0.0; 6]);
        if c.prefetch {
            // The other thread's spheres this group reads: ask for their lines before the blocks need them.
            let r = &c.group_remote[g];
            prefetch_rows::<false>(c.xr.as_ptr() as *const u8, 32, 32, r);
            prefetch_rows::<false>(sp.vel.as_ptr() as *const u8, 24, 24, r);
            prefetch_rows::<false>(sp.omega.as_ptr() as *const u8, 24, 24, r);
        }
    }
    let mut k = 0usize;
    while k < nt {
        let cnt = (nt - k).min(LANES);
        // Lanes past the list's end repeat its last entry; their results are dropped.
        let e: [[u32; 2]; LANES] = std::array::from_fn(|l| buf[k + l.min(cnt - 1)]);
        let (mut mi, mut mj) = ([0.0; LANES], [0.0; LANES]);
        let mut pair = [0usize; LANES];
        let mut is = [0usize; LANES];
        let mut js = [0usize; LANES];
        for l in 0..LANES {
            let (s, i) = (e[l][0] as usize, e[l][1] as usize);
            // SAFETY: as in pass 1 (i < n, j < n).
            unsafe {
                let j = *nl.partner.get_unchecked(s) as usize;
                is[l] = i;
                js[l] = j;
                mi[l] = *sp.mass_kg.get_unchecked(i);
                mj[l] = *sp.mass_kg.get_unchecked(j);
                pair[l] = *sp.material.get_unchecked(i) as usize * c.nmat + *sp.material.get_unchecked(j) as usize;
            }
        }
        // SAFETY: every i and j is < n, the length of all per-sphere arrays and of `xr`.
        let k4 = unsafe { load_kin(c.xr, sp, &is, &js) };
        let (xi, xj, vi, vj, wi, wj) = (k4.xi, k4.xj, k4.vi, k4.vj, k4.wi, k4.wj);
        let (ri, rj, mi, mj) = (k4.ri, k4.rj, Lane::new(mi), Lane::new(mj));
        // The geometry of the scalar kernel, lane by lane (same operations, same order).
        let d: L3 = std::array::from_fn(|q| xi[q] - xj[q]);
        let radsum = ri + rj;
        let r = dot3(&d, &d).sqrt();
        let rinv = splat(1.0) / r;
        let en: L3 = std::array::from_fn(|q| d[q] * rinv);
        let delta = radsum - r;
        let vr: L3 = std::array::from_fn(|q| vi[q] - vj[q]);
        let vn = dot3(&vr, &en);
        let cri = ri - splat(0.5) * delta;
        let crj = rj - splat(0.5) * delta;
        let vtr: L3 = if L::TANGENTIAL {
            let nvn = neg(vn);
            let vt: L3 = std::array::from_fn(|q| vr[q] + nvn * en[q]);
            let wr: L3 = std::array::from_fn(|q| wi[q] * cri + wj[q] * crj);
            let x = cross3(&en, &wr);
            std::array::from_fn(|q| vt[q] + x[q])
        } else {
            [splat(0.0); 3]
        };
        let g = GeomLanes {
            en,
            overlap_m: delta,
            r_eff_m: ri * rj / radsum,
            r_ave_m: if sp.r_ave_radius.is_empty() {
                splat(0.5) * radsum
            } else {
                // SAFETY: every i and j is < n = r_ave_radius.len() (set for every sphere when set at all).
                let ra = |ix: &[usize; LANES]| Lane::new(ix.map(|i| unsafe { *sp.r_ave_radius.get_unchecked(i) }));
                splat(0.5) * (ra(&is) + ra(&js))
            },
            m_eff_kg: mi * mj / (mi + mj),
            vn,
            vtr,
            w_rel: if L::ROLLING { std::array::from_fn(|q| wi[q] - wj[q]) } else { [splat(0.0); 3] },
            pair,
        };
        // SAFETY: the slots of this group are owned by block b's owners.
        let mut hl: [L::History; LANES] = std::array::from_fn(|l| unsafe { *c.hist.at(e[l][0] as usize) });
        let out = c.law.interact_lanes(&g, &mut hl, c.dt);
        let f: L3 = std::array::from_fn(|q| out.tangential_n[q] + out.normal_n * en[q]);
        let (tor_i, tor_j) = if torque_on {
            let tor = cross3(&en, &out.tangential_n);
            let (nci, ncj) = (neg(cri), neg(crj));
            (
                std::array::from_fn(|q| tor[q] * nci + out.rolling_nm[q]),
                std::array::from_fn(|q| tor[q] * ncj - out.rolling_nm[q]),
            )
        } else {
            ([splat(0.0); 3], [splat(0.0); 3])
        };
        let (delta, ri, rj) = (delta.to_array(), ri.to_array(), rj.to_array());
        let arr = |x: &L3| -> [[f64; LANES]; 3] { std::array::from_fn(|q| x[q].to_array()) };
        let (f, tor_i, tor_j) = (arr(&f), arr(&tor_i), arr(&tor_j));
        let (damping_w, friction_w) = (out.damping_w.to_array(), out.friction_w.to_array());
        for l in 0..cnt {
            let (s, i, j) = (e[l][0] as usize, e[l][1] as usize, js[l]);
            let fl = [f[0][l], f[1][l], f[2][l]];
            // SAFETY: slot s and owner i belong to block b.
            unsafe {
                *c.hist.at(s) = hl[l];
                *c.pf.at(s) = fl;
                let o = c.own.at(i);
                o[0] += fl[0];
                o[1] += fl[1];
                o[2] += fl[2];
                // SAFETY (SCATTER): only one block of this summation group runs at a time, so no other
                // reference to this group's rev[j] exists.
                if SCATTER {
                    let r = rev.at(j);
                    r[0] -= fl[0];
                    r[1] -= fl[1];
                    r[2] -= fl[2];
                }
                if torque_on {
                    let ti: V3 = std::array::from_fn(|q| tor_i[q][l]);
                    let tj: V3 = std::array::from_fn(|q| tor_j[q][l]);
                    o[3] += ti[0];
                    o[4] += ti[1];
                    o[5] += ti[2];
                    *c.pt.at(s) = tj;
                    if SCATTER {
                        let r = rev.at(j);
                        r[3] += tj[0];
                        r[4] += tj[1];
                        r[5] += tj[2];
                    }
                }
            }
            p.contacts += 1;
            let rmin = ri[l].min(rj[l]);
            if delta[l] > p.max_ratio * rmin {
                p.max_ratio = delta[l] / rmin;
                p.ratio_at = (i as u32, j as u32, u32::MAX);
            }
            if TALLY {
                p.damping_w += damping_w[l];
                p.friction_w += friction_w[l];
            }
        }
        k += cnt;
    }
    // SAFETY: partial b belongs to block b.
    unsafe {
        let q = c.parts.at(b);
        q.contacts = p.contacts;
        q.max_ratio = p.max_ratio;
        q.ratio_at = p.ratio_at;
        q.damping_w = p.damping_w;
        q.friction_w = p.friction_w;
    }
}

/// [`pair_block`] compiled for AVX2 (chosen at run time; the arithmetic and so the bits are the same).
///
/// # Safety
/// As [`pair_block`], and the CPU must support AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
pub(super) unsafe fn pair_block_avx2<L: ContactLaw, const TALLY: bool, const SCATTER: bool>(
    c: &PairCtx<'_, L>,
    b: usize,
) {
    // SAFETY: forwarded.
    unsafe { pair_block::<L, TALLY, SCATTER>(c, b) }
}

/// Whether this CPU runs the AVX2 build of the pair kernel (detected once; `AGGPACK_NO_AVX2` set in the
/// environment forces the baseline build, for comparisons).
pub(super) fn use_avx2() -> bool {
    static AVX2: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *AVX2.get_or_init(|| {
        #[cfg(target_arch = "x86_64")]
        {
            std::env::var_os("AGGPACK_NO_AVX2").is_none() && std::arch::is_x86_feature_detected!("avx2")
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            false
        }
    })
}
