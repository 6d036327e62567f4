//! Pass 1 of the pair kernel: which half-list slots touch now.
//!
//! For slot `s` (owner `i`, partner `j`), touch is `|x_i - x_j|^2 < (r_i + r_j)^2`, with `d . d` summed as
//! `(d0 d0 + d1 d1) + d2 d2`. Touching slots are appended to one list, slots that touched at their last
//! evaluation and no longer do ("stale": their force and history must be reset) to another, and the slot's
//! `active` flag is set to the new state. Both lists hold `[slot, owner]` in slot order.
//!
//! **Why by hand.** This test runs on every slot of the Verlet list at every step (about 4 slots per sphere on the
//! settle scene, two of them touching) and was a quarter of the pair kernel's samples, about 30 instructions per slot.
//! Where the build targets AVX-512 or AVX2 (`.cargo/config.toml` builds for the host CPU) it runs on four slots at
//! once, across owners: each sphere's position and radius are one 32-byte record (`[x, y, z, r]`), so a sphere is one
//! vector load; the four records' differences are squared, transposed and summed, compared in one packed compare, and
//! the lists are written with compress instructions (AVX-512) or a permutation from a 16-entry table (AVX2), with no
//! branch on the unpredictable touch; on an AVX2-only CPU it shortens the one-thread step by about a tenth
//! (docs/PERFORMANCE.md, "The touch pass"). Masked gathers of the separate position and radius arrays, eight slots per
//! owner, were tried first and were no faster than the scalar loop (gathers cost about a load per lane). No crate
//! offers compress stores behind a portable type (`wide` has none). The scalar form is the same test, branch-free as
//! well; both give the same lists and flags (the same IEEE operations in the same order, and a compare has no
//! rounding), which the tests check.

/// Entries a list may be written past its end by one vector store (the lists need this much room beyond the
/// slot count).
pub(crate) const OVERHANG: usize = 4;

/// What the scan reads and writes, as raw pointers (the pair kernel owns disjoint slot ranges per block).
pub(crate) struct Slots {
    /// Partner of each slot.
    pub partner: *const u32,
    /// Owner of each slot.
    pub owner: *const u32,
    /// Per sphere, `[x, y, z, r]`.
    pub xr: *const [f64; 4],
    /// Whether each slot touched at its last evaluation (rewritten).
    pub active: *mut bool,
    /// The touching list (`[slot, owner]`).
    pub touching: *mut [u32; 2],
    /// The stale list (`[slot, owner]`).
    pub stale: *mut [u32; 2],
}

/// Scans the slots `s0..s1`, appending to the lists at `*nt` and `*ns`.
///
/// # Safety
/// `s0..s1` are valid slot indices of `partner`, `owner` and `active`, every partner and owner is a valid
/// sphere index of `xr`, slot indices fit in `u32`, no other thread touches these slots, and both lists have
/// room for `s1 - s0 + OVERHANG` more entries.
#[inline(always)]
pub(crate) unsafe fn scan(p: &Slots, s0: usize, s1: usize, nt: &mut usize, ns: &mut usize) {
    #[cfg(all(
        target_arch = "x86_64",
        target_feature = "avx512f",
        target_feature = "avx512vl",
        target_feature = "bmi2"
    ))]
    // SAFETY: forwarded; the CPU features are enabled at compile time.
    unsafe {
        scan_avx512(p, s0, s1, nt, ns)
    }
    #[cfg(all(
        target_arch = "x86_64",
        target_feature = "avx2",
        not(all(target_feature = "avx512f", target_feature = "avx512vl", target_feature = "bmi2"))
    ))]
    // SAFETY: forwarded; the CPU feature is enabled at compile time.
    unsafe {
        scan_avx2(p, s0, s1, nt, ns)
    }
    #[cfg(not(all(
        target_arch = "x86_64",
        any(
            target_feature = "avx2",
            all(target_feature = "avx512f", target_feature = "avx512vl", target_feature = "bmi2")
        )
    )))]
    // SAFETY: forwarded.
    unsafe {
        scan_scalar(p, s0, s1, nt, ns)
    }
}

/// [`scan`] one slot at a time.
///
/// # Safety
/// As [`scan`].
#[inline(always)]
pub(crate) unsafe fn scan_scalar(p: &Slots, s0: usize, s1: usize, nt: &mut usize, ns: &mut usize) {
    let (mut t, mut st) = (*nt, *ns);
    for s in s0..s1 {
        // SAFETY: as the caller promises.
        unsafe {
            let (i, j) = (*p.owner.add(s), *p.partner.add(s) as usize);
            let (a, b) = (*p.xr.add(i as usize), *p.xr.add(j));
            let d = [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
            let radsum = a[3] + b[3];
            let touch = d[0] * d[0] + d[1] * d[1] + d[2] * d[2] < radsum * radsum;
            let active = &mut *p.active.add(s);
            let stale = !touch & *active;
            *active = touch;
            // Written to both lists, kept where the flag says (no branch).
            *p.touching.add(t) = [s as u32, i];
            *p.stale.add(st) = [s as u32, i];
            t += touch as usize;
            st += stale as usize;
        }
    }
    (*nt, *ns) = (t, st);
}

/// For slots `s..s + 4`: per lane the squared centre distance `(dx^2 + dy^2) + dz^2` and the squared radius
/// sum, and the `[slot, owner]` list entries (one little-endian u64 each, slot in the low half). Shared by the
/// AVX-512 and AVX2 scans, which differ in how they compare, flag and compress.
///
/// # Safety
/// The slots are valid, their owners and partners valid spheres of `xr`; the CPU has AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
unsafe fn four_slots(
    p: &Slots,
    s: usize,
) -> (std::arch::x86_64::__m256d, std::arch::x86_64::__m256d, std::arch::x86_64::__m256i) {
    use std::arch::x86_64::*;
    let (owner, partner, xr) = (p.owner, p.partner, p.xr as *const f64);
    // SAFETY: as the caller promises.
    unsafe {
        // Per lane: [dx, dy, dz, r_i + r_j] squared.
        let sq = |k: usize| {
            let (i, j) = (*owner.add(s + k) as usize, *partner.add(s + k) as usize);
            let a = _mm256_loadu_pd(xr.add(4 * i));
            let b = _mm256_loadu_pd(xr.add(4 * j));
            let d = _mm256_blend_pd::<0b1000>(_mm256_sub_pd(a, b), _mm256_add_pd(a, b));
            _mm256_mul_pd(d, d)
        };
        let (q0, q1, q2, q3) = (sq(0), sq(1), sq(2), sq(3));
        // Transpose: t0 = [x0 x1 z0 z1], t1 = [y0 y1 r0 r1], t2, t3 likewise for lanes 2 and 3.
        let (t0, t1) = (_mm256_unpacklo_pd(q0, q1), _mm256_unpackhi_pd(q0, q1));
        let (t2, t3) = (_mm256_unpacklo_pd(q2, q3), _mm256_unpackhi_pd(q2, q3));
        let dx2 = _mm256_permute2f128_pd::<0x20>(t0, t2);
        let dz2 = _mm256_permute2f128_pd::<0x31>(t0, t2);
        let dy2 = _mm256_permute2f128_pd::<0x20>(t1, t3);
        let rs2 = _mm256_permute2f128_pd::<0x31>(t1, t3);
        let dd = _mm256_add_pd(_mm256_add_pd(dx2, dy2), dz2);
        let own = _mm256_cvtepu32_epi64(_mm_loadu_si128(owner.add(s) as *const __m128i));
        let iota = _mm256_set_epi64x(3, 2, 1, 0);
        let ent = _mm256_or_si256(_mm256_slli_epi64::<32>(own), _mm256_add_epi64(_mm256_set1_epi64x(s as i64), iota));
        (dd, rs2, ent)
    }
}

/// [`scan`] on four slots at a time (AVX-512 F and VL on 256-bit registers, BMI2 for the flags); a range's last
/// one to three slots go through [`scan_scalar`].
///
/// # Safety
/// As [`scan`]; the CPU must have AVX-512 F and VL and BMI2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512vl,bmi2")]
#[cfg_attr(
    not(all(target_feature = "avx512f", target_feature = "avx512vl", target_feature = "bmi2")),
    allow(dead_code) // Only the tests call it where the build does not target AVX-512.
)]
pub(crate) unsafe fn scan_avx512(p: &Slots, s0: usize, s1: usize, nt: &mut usize, ns: &mut usize) {
    use std::arch::x86_64::*;
    let (mut t, mut st) = (*nt, *ns);
    let mut s = s0;
    while s + 4 <= s1 {
        // SAFETY: slots s..s + 4 are in the caller's range, their owners and partners valid spheres; the stores
        // write the caller's slots and list room.
        unsafe {
            let (dd, rs2, ent) = four_slots(p, s);
            let touch = _mm256_cmp_pd_mask::<_CMP_LT_OQ>(dd, rs2);
            // The four flags as one little-endian word (bools are the bytes 0 and 1).
            let act = p.active.add(s) as *mut u32;
            let was = _pext_u32(act.read_unaligned(), 0x0101_0101) as u8;
            act.write_unaligned(_pdep_u32(touch as u32, 0x0101_0101));
            let stale = was & !touch;
            _mm256_storeu_si256(p.touching.add(t) as *mut __m256i, _mm256_maskz_compress_epi64(touch, ent));
            _mm256_storeu_si256(p.stale.add(st) as *mut __m256i, _mm256_maskz_compress_epi64(stale, ent));
            t += touch.count_ones() as usize;
            st += stale.count_ones() as usize;
        }
        s += 4;
    }
    (*nt, *ns) = (t, st);
    // SAFETY: as the caller promises.
    unsafe { scan_scalar(p, s, s1, nt, ns) };
}

/// For each 4-bit touch mask, the `vpermd` indices that move the set lanes' 64-bit entries to the front, in
/// lane order (the rest is written and not counted).
#[cfg(target_arch = "x86_64")]
static COMPRESS_4X64: [[u32; 8]; 16] = {
    let mut lut = [[0u32; 8]; 16];
    let mut m = 0;
    while m < 16 {
        let (mut l, mut k) = (0, 0);
        while l < 4 {
            if m & (1 << l) != 0 {
                lut[m][2 * k] = 2 * l as u32;
                lut[m][2 * k + 1] = 2 * l as u32 + 1;
                k += 1;
            }
            l += 1;
        }
        m += 1;
    }
    lut
};

/// [`scan`] on four slots at a time with AVX2 only (no compress store: the set lanes are moved to the front by a
/// permutation from a 16-entry table; no fast `pext` on every AVX2 CPU: the flags are packed and unpacked by
/// multiplications whose partial products never overlap); a range's last one to three slots go through
/// [`scan_scalar`]. The same lists and flags as the scalar form.
///
/// # Safety
/// As [`scan`]; the CPU must have AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[cfg_attr(
    not(all(
        target_feature = "avx2",
        not(all(target_feature = "avx512f", target_feature = "avx512vl", target_feature = "bmi2"))
    )),
    allow(dead_code) // Only the tests call it where the build targets AVX-512 or no AVX2.
)]
pub(crate) unsafe fn scan_avx2(p: &Slots, s0: usize, s1: usize, nt: &mut usize, ns: &mut usize) {
    use std::arch::x86_64::*;
    let (mut t, mut st) = (*nt, *ns);
    let mut s = s0;
    while s + 4 <= s1 {
        // SAFETY: slots s..s + 4 are in the caller's range, their owners and partners valid spheres; the stores
        // write the caller's slots and list room; the table index is a 4-bit mask.
        unsafe {
            let (dd, rs2, ent) = four_slots(p, s);
            let touch = _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_LT_OQ>(dd, rs2)) as u32;
            // The four flags as one little-endian word (bools are the bytes 0 and 1): byte k to bit k and back.
            let act = p.active.add(s) as *mut u32;
            let was = ((u64::from(act.read_unaligned()) * 0x0020_4081) >> 21) as u32 & 0xF;
            act.write_unaligned(touch.wrapping_mul(0x0020_4081) & 0x0101_0101);
            let stale = was & !touch;
            let packed = |m: u32| {
                let ix = _mm256_loadu_si256(COMPRESS_4X64.as_ptr().add(m as usize) as *const __m256i);
                _mm256_permutevar8x32_epi32(ent, ix)
            };
            _mm256_storeu_si256(p.touching.add(t) as *mut __m256i, packed(touch));
            _mm256_storeu_si256(p.stale.add(st) as *mut __m256i, packed(stale));
            t += touch.count_ones() as usize;
            st += stale.count_ones() as usize;
        }
        s += 4;
    }
    (*nt, *ns) = (t, st);
    // SAFETY: as the caller promises.
    unsafe { scan_scalar(p, s, s1, nt, ns) };
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// Random spheres and slots with every case: touching, separated, exactly at contact, stale and not, owners
    /// with no slot, and lists of every length mod 4.
    #[allow(clippy::type_complexity)]
    fn case(seed: u64) -> (Vec<[f64; 4]>, Vec<u32>, Vec<u32>, Vec<bool>) {
        let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
        let n = 300;
        let mut xr: Vec<[f64; 4]> = (0..n)
            .map(|_| {
                let mut q: [f64; 4] = std::array::from_fn(|_| rng.random_range(0.0..0.02));
                q[3] = rng.random_range(0.001..0.004);
                q
            })
            .collect();
        // Spheres 0 and 1 exactly at contact (binary fractions: distance = r0 + r1 exactly): not touching.
        xr[0] = [0.0078125, 0.01, 0.01, 0.0009765625];
        xr[1] = [0.009765625, 0.01, 0.01, 0.0009765625];
        let (mut owner, mut partner) = (Vec::new(), Vec::new());
        for k in 0..n {
            let m = if k % 7 == 0 { 0 } else { rng.random_range(0..12) };
            for _ in 0..m {
                owner.push(k as u32);
                partner.push(rng.random_range(0..n) as u32);
            }
        }
        owner[0] = 0;
        partner[0] = 1;
        let active = (0..partner.len()).map(|_| rng.random_bool(0.5)).collect();
        (xr, owner, partner, active)
    }

    /// Which form of the scan a test runs.
    #[derive(Clone, Copy)]
    #[allow(dead_code)] // The vector forms exist on x86-64 only.
    enum Kind {
        Scalar,
        Avx2,
        Avx512,
    }

    /// The lists and flags of a scan of `lo..hi` (the rest of the slots in chunks of `chunk`).
    fn run(kind: Kind, seed: u64, chunk: usize) -> (Vec<[u32; 2]>, Vec<[u32; 2]>, Vec<bool>) {
        let (xr, owner, partner, mut active) = case(seed);
        let m = partner.len();
        let mut touching = vec![[0u32; 2]; m + OVERHANG];
        let mut stale = vec![[0u32; 2]; m + OVERHANG];
        let p = Slots {
            partner: partner.as_ptr(),
            owner: owner.as_ptr(),
            xr: xr.as_ptr(),
            active: active.as_mut_ptr(),
            touching: touching.as_mut_ptr(),
            stale: stale.as_mut_ptr(),
        };
        let (mut nt, mut ns) = (0, 0);
        let mut s0 = 0;
        while s0 < m {
            let s1 = (s0 + chunk).min(m);
            // SAFETY: valid indices, lists of m + OVERHANG entries; `avx` only where the CPU has AVX-512.
            unsafe {
                match kind {
                    #[cfg(target_arch = "x86_64")]
                    Kind::Avx512 => scan_avx512(&p, s0, s1, &mut nt, &mut ns),
                    #[cfg(target_arch = "x86_64")]
                    Kind::Avx2 => scan_avx2(&p, s0, s1, &mut nt, &mut ns),
                    _ => scan_scalar(&p, s0, s1, &mut nt, &mut ns),
                }
            }
            s0 = s1;
        }
        touching.truncate(nt);
        stale.truncate(ns);
        (touching, stale, active)
    }

    #[test]
    fn scalar_scan_lists_what_it_should() {
        let (xr, owner, partner, active0) = case(3);
        let (t, st, a) = run(Kind::Scalar, 3, usize::MAX);
        for s in 0..partner.len() {
            let (i, j) = (owner[s] as usize, partner[s] as usize);
            let d = crate::math::sub([xr[i][0], xr[i][1], xr[i][2]], [xr[j][0], xr[j][1], xr[j][2]]);
            let touch = crate::math::dot(d, d) < (xr[i][3] + xr[j][3]).powi(2);
            assert_eq!(a[s], touch);
            assert_eq!(t.contains(&[s as u32, i as u32]), touch);
            assert_eq!(st.contains(&[s as u32, i as u32]), active0[s] && !touch);
        }
        assert!(!a[0], "exact contact is not touching");
        assert!(!t.is_empty() && !st.is_empty());
        assert!(t.windows(2).all(|w| w[0][0] < w[1][0]) && st.windows(2).all(|w| w[0][0] < w[1][0]), "slot order");
    }

    /// The lists and flags of a vector form equal the scalar form's on 20 cases in 6 chunkings.
    #[cfg(target_arch = "x86_64")]
    fn equals_scalar_scan(kind: Kind) {
        for seed in 0..20 {
            for chunk in [1, 2, 3, 5, 128, usize::MAX] {
                let (v, sc) = (run(kind, seed, chunk), run(Kind::Scalar, seed, chunk));
                assert_eq!(v, sc, "seed {seed}, ranges of {chunk}");
            }
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[test]
    fn vector_scan_equals_scalar_scan() {
        if !(is_x86_feature_detected!("avx512f")
            && is_x86_feature_detected!("avx512vl")
            && is_x86_feature_detected!("bmi2"))
        {
            eprintln!("no AVX-512 here: the AVX-512 scan is not run");
            return;
        }
        equals_scalar_scan(Kind::Avx512);
    }

    #[cfg(target_arch = "x86_64")]
    #[test]
    fn avx2_scan_equals_scalar_scan() {
        if !is_x86_feature_detected!("avx2") {
            eprintln!("no AVX2 here: the AVX2 scan is not run");
            return;
        }
        equals_scalar_scan(Kind::Avx2);
    }

    #[cfg(target_arch = "x86_64")]
    #[test]
    fn the_compress_table_lists_set_lanes_in_order() {
        for (m, ix) in COMPRESS_4X64.iter().enumerate() {
            let lanes: Vec<u32> = (0..4).filter(|l| m & (1 << l) != 0).collect();
            for (k, &l) in lanes.iter().enumerate() {
                assert_eq!(ix[2 * k..2 * k + 2], [2 * l, 2 * l + 1], "mask {m:04b}");
            }
        }
    }
}
