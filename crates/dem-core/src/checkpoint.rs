//! Checkpoint and restart, bit for bit.
//!
//! A checkpoint holds every value the next step reads: sphere and clump state (including the forces of the last
//! step, which velocity Verlet's first half-kick needs), wall geometry and motion, the neighbour list with its
//! per-contact histories and pair forces, the wall candidates and their histories, and the energy ledger. A
//! scene rebuilt from the same scene file and restored from a checkpoint therefore continues exactly as the
//! run that wrote it (test `checkpoint_restart_is_bitwise`). Files are written atomically (temporary file,
//! fsync, rename), so a killed run loses at most one checkpoint interval.
//!
//! Format: little-endian; magic `AGPKDEM4`, the law's type name, sizes, then the arrays as raw `f64`/`u32`
//! bits, then a 16-byte trailer: the length of everything before it and its FNV-1a 64-bit hash ([`seal`]). A
//! truncated, extended or altered file is refused before any field is read: the length catches a cut, and the
//! hash any change of one byte (FNV-1a's steps are bijections of its state, so two inputs that differ in one
//! byte never collide) and almost every larger one. It is an internal format, tied to this version of dem-core
//! (3: the storage holds the spacer block, `scene::SPACER_MIN_SPHERES`; 4: the trailer).

use std::path::Path;

use crate::error::DemError;
use crate::law::{ContactLaw, HistoryData};
use crate::math::V3;
use crate::scene::Scene;
use crate::walls::WallShape;

const MAGIC: &[u8; 8] = b"AGPKDEM4";

/// Bytes of the trailer: body length and FNV-1a hash, each a little-endian `u64`.
pub const TRAILER_BYTES: usize = 16;

/// FNV-1a, 64 bit.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bytes {
        h ^= u64::from(*b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    h
}

/// `body` with its trailer appended: the body's length and FNV-1a hash, as the checkpoint files carry them
/// (dem-core's and sgc-sim's).
pub fn seal(mut body: Vec<u8>) -> Vec<u8> {
    let (len, hash) = (body.len() as u64, fnv1a64(&body));
    body.extend_from_slice(&len.to_le_bytes());
    body.extend_from_slice(&hash.to_le_bytes());
    body
}

/// The body of a sealed file ([`seal`]), or why it is damaged: too short for its trailer, a length that is not
/// the file's (truncated or extended), or a hash that is not the body's (altered).
pub fn unseal(bytes: &[u8]) -> Result<&[u8], String> {
    let Some(body_len) = bytes.len().checked_sub(TRAILER_BYTES) else {
        return Err(format!("damaged: {} bytes, shorter than its {TRAILER_BYTES}-byte trailer", bytes.len()));
    };
    let (body, trailer) = bytes.split_at(body_len);
    let word = |k: usize| {
        let mut w = [0u8; 8];
        w.copy_from_slice(&trailer[8 * k..8 * k + 8]);
        u64::from_le_bytes(w)
    };
    if word(0) != body_len as u64 {
        return Err(format!(
            "damaged: truncated or extended (the trailer records {} bytes before it, the file has {body_len})",
            word(0)
        ));
    }
    if word(1) != fnv1a64(body) {
        return Err("damaged: the checksum does not match the contents (a changed byte)".into());
    }
    Ok(body)
}

struct W(Vec<u8>);
impl W {
    fn u64(&mut self, v: u64) {
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn f64(&mut self, v: f64) {
        self.u64(v.to_bits());
    }
    fn v3s(&mut self, v: &[V3]) {
        self.u64(v.len() as u64);
        for x in v {
            for c in x {
                self.f64(*c);
            }
        }
    }
    fn f64s(&mut self, v: &[f64]) {
        self.u64(v.len() as u64);
        for x in v {
            self.f64(*x);
        }
    }
    fn u32s(&mut self, v: &[u32]) {
        self.u64(v.len() as u64);
        for x in v {
            self.0.extend_from_slice(&x.to_le_bytes());
        }
    }
    fn hist<H: HistoryData>(&mut self, v: &[H]) {
        let mut buf = Vec::with_capacity(v.len() * H::LEN);
        for h in v {
            h.write(&mut buf);
        }
        self.u64(v.len() as u64);
        self.f64s(&buf);
    }
}

struct R<'a> {
    b: &'a [u8],
    at: usize,
    path: &'a Path,
}
impl R<'_> {
    fn err(&self, m: &str) -> DemError {
        DemError::Checkpoint { path: self.path.to_path_buf(), message: format!("{m} (at byte {})", self.at) }
    }
    fn u64(&mut self) -> Result<u64, DemError> {
        let s = self.b.get(self.at..self.at + 8).ok_or_else(|| self.err("truncated"))?;
        self.at += 8;
        Ok(u64::from_le_bytes(s.try_into().expect("8 bytes")))
    }
    fn f64(&mut self) -> Result<f64, DemError> {
        Ok(f64::from_bits(self.u64()?))
    }
    fn len(&mut self, expect: Option<usize>, what: &str) -> Result<usize, DemError> {
        let n = self.u64()? as usize;
        if let Some(e) = expect {
            if n != e {
                return Err(self.err(&format!("{what}: {n} entries, the scene has {e}")));
            }
        }
        if n > self.b.len() {
            return Err(self.err(&format!("{what}: length {n} exceeds the file")));
        }
        Ok(n)
    }
    fn v3s(&mut self, expect: Option<usize>, what: &str) -> Result<Vec<V3>, DemError> {
        let n = self.len(expect, what)?;
        (0..n).map(|_| Ok([self.f64()?, self.f64()?, self.f64()?])).collect()
    }
    fn f64s(&mut self, expect: Option<usize>, what: &str) -> Result<Vec<f64>, DemError> {
        let n = self.len(expect, what)?;
        (0..n).map(|_| self.f64()).collect()
    }
    fn u32s(&mut self, what: &str) -> Result<Vec<u32>, DemError> {
        let n = self.len(None, what)?;
        (0..n)
            .map(|_| {
                let s = self.b.get(self.at..self.at + 4).ok_or_else(|| self.err("truncated"))?;
                self.at += 4;
                Ok(u32::from_le_bytes(s.try_into().expect("4 bytes")))
            })
            .collect()
    }
    fn hist<H: HistoryData>(&mut self, what: &str) -> Result<Vec<H>, DemError> {
        let n = self.len(None, what)?;
        let flat = self.f64s(Some(n * H::LEN), what)?;
        Ok((0..n).map(|k| H::read(&flat[k * H::LEN..])).collect())
    }
}

impl<L: ContactLaw> Scene<L> {
    /// The checkpoint as bytes.
    pub fn checkpoint_bytes(&self) -> Vec<u8> {
        let mut w = W(Vec::with_capacity(1 << 16));
        w.0.extend_from_slice(MAGIC);
        let name = std::any::type_name::<L>().as_bytes();
        w.u64(name.len() as u64);
        w.0.extend_from_slice(name);
        w.u64(self.step);
        w.f64(self.time_s);
        w.f64(self.dt_s);
        let sp = &self.spheres;
        w.u32s(&self.user_of);
        w.u64(self.next_sort_step);
        w.v3s(&sp.pos);
        w.v3s(&sp.vel);
        w.v3s(&sp.omega);
        w.v3s(&sp.force);
        w.v3s(&sp.torque);
        w.u64(self.walls.len() as u64);
        for (wall, prev) in self.walls.iter().zip(&self.wall_shape_prev) {
            for shape in [wall.shape, *prev] {
                match shape {
                    WallShape::Plane { point_m, normal } => {
                        w.u64(0);
                        w.v3s(&[point_m, normal]);
                    }
                    WallShape::Cylinder { base_m, axis, radius_m, length_m } => {
                        w.u64(1);
                        w.v3s(&[base_m, axis]);
                        w.f64s(&[radius_m, length_m]);
                    }
                }
            }
            let m = wall.motion;
            w.v3s(&[m.velocity_m_s, m.angular_velocity_rad_s, m.pivot_m, wall.load.force_n, wall.load.moment_nm]);
            w.u64(wall.load.contacts as u64);
            w.f64(wall.load.stiffness_n_m);
        }
        w.f64(self.wall_travel_m);
        w.v3s(&[self.wall_ref_c]);
        w.f64(self.wall_ref_r);
        let cl_n = self.clumps.as_ref().map(|c| c.len()).unwrap_or(0);
        w.u64(cl_n as u64);
        if let Some(c) = &self.clumps {
            w.v3s(&c.pos);
            w.v3s(&c.vel);
            let q: Vec<f64> = c.orientation.iter().flat_map(|q| q.iter().copied()).collect();
            w.f64s(&q);
            w.v3s(&c.ang_mom);
            w.v3s(&c.omega);
            w.v3s(&c.force);
            w.v3s(&c.torque);
        }
        w.u32s(&self.nl.start);
        w.u32s(&self.nl.partner);
        w.v3s(&self.nl.pos_at_build);
        w.u64(self.nl.builds);
        w.hist(&self.hist);
        w.v3s(&self.pair_f);
        let pt: Vec<f64> = self.pair_t.iter().flat_map(|t| t.iter().copied()).collect();
        w.f64s(&pt);
        w.u32s(&self.wall_cand_start);
        let wc: Vec<u32> = self.wall_cand.iter().map(|&c| c as u32).collect();
        w.u32s(&wc);
        w.hist(&self.wall_hist);
        w.v3s(&self.wall_f);
        let l = &self.ledger;
        w.f64s(&[
            l.initial_total_j,
            l.initial_potential_j,
            l.wall_work_j,
            l.wall_work_pos_j,
            l.damping_j,
            l.friction_j,
        ]);
        seal(w.0)
    }

    /// Writes a checkpoint atomically.
    pub fn write_checkpoint(&self, path: &Path) -> Result<(), DemError> {
        crate::io::write_atomic(path, &self.checkpoint_bytes())
    }

    /// Restores a checkpoint written by a scene built from the same description (same spheres, clumps, walls,
    /// law and dt); refuses anything else.
    pub fn restore_checkpoint(&mut self, path: &Path) -> Result<(), DemError> {
        let bytes = std::fs::read(path).map_err(|e| DemError::io(path, e))?;
        self.restore_checkpoint_bytes(&bytes, path)
    }

    /// Restores from bytes (see [`Scene::restore_checkpoint`]); `path` only names the source in errors.
    pub fn restore_checkpoint_bytes(&mut self, bytes: &[u8], path: &Path) -> Result<(), DemError> {
        let mut r = R { b: bytes, at: 0, path };
        // Another version: the magic's first seven bytes, then another digit (a file cut inside the magic is not
        // a checkpoint at all).
        if bytes.get(..8).is_some_and(|m| m[..7] == MAGIC[..7] && m != MAGIC.as_slice()) {
            return Err(r.err("a dem-core checkpoint of another format version (made by another dem-core release)"));
        }
        if bytes.get(..8) != Some(MAGIC.as_slice()) {
            return Err(r.err("not a dem-core checkpoint"));
        }
        let bytes = unseal(bytes).map_err(|m| r.err(&m))?;
        r.b = bytes;
        r.at = 8;
        let nlen = r.len(None, "law name")?;
        let name = bytes.get(r.at..r.at + nlen).ok_or_else(|| r.err("truncated"))?;
        r.at += nlen;
        if name != std::any::type_name::<L>().as_bytes() {
            return Err(r.err(&format!(
                "written with law {}, not {}",
                String::from_utf8_lossy(name),
                std::any::type_name::<L>()
            )));
        }
        let step = r.u64()?;
        let time = r.f64()?;
        let dt = r.f64()?;
        if dt.to_bits() != self.dt_s.to_bits() {
            return Err(r.err(&format!("dt {dt:e} s differs from the scene's {:e} s", self.dt_s)));
        }
        let n = self.spheres.len();
        let user_of = r.u32s("sphere order")?;
        let mut seen = vec![false; n];
        if user_of.len() != n
            || user_of.iter().any(|&u| (u as usize) >= n || std::mem::replace(&mut seen[u as usize], true))
        {
            return Err(r.err("sphere order is not a permutation of the scene's spheres"));
        }
        let next_sort_step = r.u64()?;
        let pos = r.v3s(Some(n), "sphere positions")?;
        let vel = r.v3s(Some(n), "sphere velocities")?;
        let omega = r.v3s(Some(n), "sphere angular velocities")?;
        let force = r.v3s(Some(n), "sphere forces")?;
        let torque = r.v3s(Some(n), "sphere torques")?;
        let nw = r.len(Some(self.walls.len()), "walls")?;
        let mut walls = self.walls.clone();
        let mut prevs = self.wall_shape_prev.clone();
        for (wall, prev) in walls.iter_mut().zip(prevs.iter_mut()).take(nw) {
            for shape in [&mut wall.shape, prev] {
                let tag = r.u64()?;
                match (tag, shape) {
                    (0, WallShape::Plane { point_m, normal }) => {
                        let v = r.v3s(Some(2), "plane")?;
                        *point_m = v[0];
                        *normal = v[1];
                    }
                    (1, WallShape::Cylinder { base_m, axis, radius_m, length_m }) => {
                        let v = r.v3s(Some(2), "cylinder")?;
                        let s = r.f64s(Some(2), "cylinder")?;
                        *base_m = v[0];
                        *axis = v[1];
                        *radius_m = s[0];
                        *length_m = s[1];
                    }
                    _ => return Err(r.err("wall kinds differ from the scene's")),
                }
            }
            let m = r.v3s(Some(5), "wall motion")?;
            wall.motion.velocity_m_s = m[0];
            wall.motion.angular_velocity_rad_s = m[1];
            wall.motion.pivot_m = m[2];
            wall.load.force_n = m[3];
            wall.load.moment_nm = m[4];
            wall.load.contacts = r.u64()? as usize;
            wall.load.stiffness_n_m = r.f64()?;
        }
        let wall_travel = r.f64()?;
        let wall_ref_c = r.v3s(Some(1), "wall reference centre")?[0];
        let wall_ref_r = r.f64()?;
        let ncl = r.len(Some(self.clumps.as_ref().map(|c| c.len()).unwrap_or(0)), "clumps")?;
        let mut clumps = self.clumps.clone();
        if let Some(c) = clumps.as_mut() {
            c.pos = r.v3s(Some(ncl), "clump positions")?;
            c.vel = r.v3s(Some(ncl), "clump velocities")?;
            let q = r.f64s(Some(4 * ncl), "clump orientations")?;
            c.orientation = (0..ncl).map(|k| [q[4 * k], q[4 * k + 1], q[4 * k + 2], q[4 * k + 3]]).collect();
            c.ang_mom = r.v3s(Some(ncl), "clump angular momenta")?;
            c.omega = r.v3s(Some(ncl), "clump angular velocities")?;
            c.force = r.v3s(Some(ncl), "clump forces")?;
            c.torque = r.v3s(Some(ncl), "clump torques")?;
        }
        let start = r.u32s("neighbour starts")?;
        let partner = r.u32s("neighbour partners")?;
        if start.len() != n + 1
            || start.first() != Some(&0)
            || start.windows(2).any(|w| w[0] > w[1])
            || start.last().copied() != Some(partner.len() as u32)
            || partner.iter().any(|&j| j as usize >= n)
        {
            return Err(r.err("inconsistent neighbour list"));
        }
        let at_build = r.v3s(Some(n), "positions at build")?;
        let builds = r.u64()?;
        let hist: Vec<L::History> = r.hist("contact histories")?;
        let pair_f = r.v3s(Some(partner.len()), "pair forces")?;
        let m = partner.len();
        let pt_flat = r.f64s(None, "pair torques")?;
        if pt_flat.len() != if L::TANGENTIAL || L::ROLLING { 3 * m } else { 0 } || hist.len() != m {
            return Err(r.err("inconsistent pair arrays"));
        }
        let pair_t: Vec<V3> =
            (0..pt_flat.len() / 3).map(|k| [pt_flat[3 * k], pt_flat[3 * k + 1], pt_flat[3 * k + 2]]).collect();
        let wcs = r.u32s("wall candidate starts")?;
        let wc = r.u32s("wall candidates")?;
        let wall_hist: Vec<L::History> = r.hist("wall histories")?;
        let wall_f = r.v3s(Some(wc.len()), "wall contact forces")?;
        if (nw > 0
            && (wcs.len() != n + 1
                || wcs.first() != Some(&0)
                || wcs.windows(2).any(|w| w[0] > w[1])
                || wcs.last().copied() != Some(wc.len() as u32)))
            || wall_hist.len() != wc.len()
            || wc.iter().any(|&w| w as usize >= nw)
        {
            return Err(r.err("inconsistent wall candidates"));
        }
        let l = r.f64s(Some(6), "energy ledger")?;
        if r.at != bytes.len() {
            return Err(r.err("trailing bytes"));
        }
        // All read and checked: commit. First bring the static per-sphere data (radius, mass, material, clump
        // membership) from this scene's storage order into the checkpoint's.
        let mut here = vec![0u32; n];
        for (k, &u) in self.user_of.iter().enumerate() {
            here[u as usize] = k as u32;
        }
        let order: Vec<u32> = user_of.iter().map(|&u| here[u as usize]).collect();
        let mut inv = vec![0u32; n];
        for (k, &o) in order.iter().enumerate() {
            inv[o as usize] = k as u32;
        }
        self.spheres.permute(&order);
        if let Some(c) = clumps.as_mut() {
            for m in c.members.iter_mut() {
                *m = inv[*m as usize];
            }
        }
        self.user_of = user_of;
        self.locate_spacer();
        self.next_sort_step = next_sort_step;
        self.invalidate_views();
        self.step = step;
        self.time_s = time;
        let sp = &mut self.spheres;
        sp.pos = pos;
        sp.vel = vel;
        sp.omega = omega;
        sp.force = force;
        sp.torque = torque;
        self.walls = walls;
        self.wall_travel_m = wall_travel;
        self.wall_ref_c = wall_ref_c;
        self.wall_ref_r = wall_ref_r;
        self.wall_shape_prev = prevs;
        self.wall_f = wall_f;
        self.clumps = clumps;
        self.nl.restore(start, partner, at_build, builds);
        self.hist = hist;
        self.pair_f = pair_f;
        self.pair_t = pair_t;
        // Conservative: every slot may be set; the next evaluation resets the separated ones to what they
        // already hold (zeros and default histories), so the run continues bit for bit.
        self.active = vec![true; m];
        self.wall_cand_start = wcs;
        self.wall_cand = wc.into_iter().map(|w| w as u16).collect();
        self.wall_hist = wall_hist;
        self.balance_split();
        self.refresh_slot_owner();
        // The storage order may differ from the scene's before the restore: recompute the kick factors and
        // the position records.
        self.refresh_kick3();
        self.refresh_xr();
        self.pad_tails();
        self.ledger.initial_total_j = l[0];
        self.ledger.initial_potential_j = l[1];
        self.ledger.wall_work_j = l[2];
        self.ledger.wall_work_pos_j = l[3];
        self.ledger.damping_j = l[4];
        self.ledger.friction_j = l[5];
        self.stopped = None;
        self.last.step = step;
        self.last.time_s = time;
        Ok(())
    }
}
