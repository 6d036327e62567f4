//! aggpack's measurements on a peer's frame: the same functions `aggpack dem run` and `aggpack sgc run` report
//! with, fed with the dumped atoms and pair contacts.

use crate::dump::{Atoms, PairContact};
use crate::PeerError;
use dem_core::analysis::{analyse_box, BoxAnalysis};
use dem_core::math::V3;
use dem_core::Spheres;
use sgc_sim::force_pdf::{of_total_forces, ForcePdf, ForcePdfOptions};
use sgc_sim::measure::{
    coarse_coordination, contact_probability, contacts_by_overlap, solid_fraction, CentralZone, ContactProbability,
    Coordination, SolidFraction,
};

/// What to measure.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ImportOptions {
    /// Box for the packing fraction and coordination number (`[analysis]` of a scene file).
    pub box_m: Option<(V3, V3)>,
    /// Cylindrical zone for the solid fraction, CN_c and the contact probabilities (section 3.3.2).
    pub zone: Option<CentralZone>,
    /// Spheres of at least this radius are coarse (CN_c, Eq 3.12, and the coarse contact probability).
    pub coarse_min_radius_m: Option<f64>,
    /// RDF contact-peak width of the contact probability (0.02 in the studies).
    pub rdf_rel_tol: f64,
}

/// Measurements in the zone.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct ZoneReport {
    /// Solid fraction (the spheres' volume inside the zone, exact).
    pub solid_fraction: SolidFraction,
    /// CN_c (Eq 3.12), with a coarse size given.
    pub coarse_coordination: Option<Coordination>,
    /// Contact probability of the coarse class (section 3.3.3).
    pub coarse_contact_probability: Option<ContactProbability>,
    /// Contact probability of the fine class.
    pub fine_contact_probability: Option<ContactProbability>,
}

/// The report of one frame.
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct FrameReport {
    /// Step.
    pub timestep: u64,
    /// Spheres.
    pub spheres: usize,
    /// Sphere-sphere contacts (from the pair dump, or by overlap without one).
    pub contacts: usize,
    /// Where the contacts come from: `pair_dump` or `overlap`.
    pub contacts_from: &'static str,
    /// Mean contacts per sphere, 2 C / N.
    pub coordination_number_all: f64,
    /// Packing fraction and coordination in the box.
    pub box_analysis: Option<BoxAnalysis>,
    /// Zone measurements.
    pub zone: Option<ZoneReport>,
    /// Normalised contact-force distribution and its Eq 5.15 fit (pair dump only).
    pub force_pdf: Option<ForcePdf>,
    /// Why the force PDF is absent, if it is.
    pub force_pdf_note: Option<String>,
}

/// Measures a frame: `pairs` from the pair dump of the same step, or `None` to take contacts by overlap.
pub fn analyse(atoms: &Atoms, pairs: Option<&[PairContact]>, opts: &ImportOptions) -> Result<FrameReport, PeerError> {
    let n = atoms.id.len();
    let (contacts, from): (Vec<(usize, usize)>, _) = match pairs {
        Some(p) => {
            let mut v = Vec::with_capacity(p.len());
            for c in p {
                let idx = |id: u64| {
                    atoms.index_of(id).ok_or_else(|| PeerError::Input {
                        what: "pair dump".into(),
                        message: format!(
                            "contact names atom {id}, which the atoms frame at step {} lacks",
                            atoms.timestep
                        ),
                    })
                };
                let (i, j) = (idx(c.id_i)?, idx(c.id_j)?);
                if i == j {
                    return Err(PeerError::Input {
                        what: "pair dump".into(),
                        message: format!("a contact of atom {} with itself", c.id_i),
                    });
                }
                v.push((i, j));
            }
            (v, "pair_dump")
        }
        None => (contacts_by_overlap(&atoms.pos_m, &atoms.radius_m, 0.0)?, "overlap"),
    };
    let mut counts = vec![0u32; n];
    for &(i, j) in &contacts {
        counts[i] += 1;
        counts[j] += 1;
    }
    let box_analysis = opts.box_m.map(|(lo, hi)| {
        let sp = Spheres { pos: atoms.pos_m.clone(), radius: atoms.radius_m.clone(), ..Spheres::default() };
        analyse_box(&sp, &counts, lo, hi)
    });
    let is_coarse: Option<Vec<bool>> =
        opts.coarse_min_radius_m.map(|r0| atoms.radius_m.iter().map(|&r| r >= r0).collect());
    let zone = match &opts.zone {
        None => None,
        Some(z) => {
            let solid = solid_fraction(&atoms.pos_m, &atoms.radius_m, z)?;
            let (cn, pc, pf) = match &is_coarse {
                None => (None, None, None),
                Some(k) => {
                    let cn = coarse_coordination(&atoms.pos_m, k, &contacts, z)?;
                    let prob = |coarse| {
                        contact_probability(&atoms.pos_m, &atoms.radius_m, k, z, coarse, opts.rdf_rel_tol).ok()
                    };
                    (Some(cn), prob(true), prob(false))
                }
            };
            Some(ZoneReport {
                solid_fraction: solid,
                coarse_coordination: cn,
                coarse_contact_probability: pc,
                fine_contact_probability: pf,
            })
        }
    };
    let (force_pdf, force_pdf_note) = match pairs {
        None => (None, Some("no pair dump: contact forces unknown".to_string())),
        Some(p) => {
            let total: Vec<f64> = p.iter().map(|c| dem_core::math::norm(c.force_on_i_n)).collect();
            match of_total_forces(&total, &ForcePdfOptions::default()) {
                Ok(f) => (Some(f), None),
                Err(e) => (None, Some(e.to_string())),
            }
        }
    };
    Ok(FrameReport {
        timestep: atoms.timestep,
        spheres: n,
        contacts: contacts.len(),
        contacts_from: from,
        coordination_number_all: if n > 0 { 2.0 * contacts.len() as f64 / n as f64 } else { 0.0 },
        box_analysis,
        zone,
        force_pdf,
        force_pdf_note,
    })
}
