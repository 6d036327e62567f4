//! # dem-core: a fast, deterministic discrete element engine
//!
//! Spheres and rigid clumps of overlapping spheres, plane and cylinder walls with prescribed motion, and contact
//! laws composed of parts, stepped by velocity Verlet on any number of threads with bitwise identical results.
//! It is what the dissertation ran in YADE: a linear spring with Coulomb friction for the binary mixtures of
//! chapter 3 (Table 3.1), Burgers visco-elastic contacts between clumped coarse particles in chapter 5
//! (Eqs 5.10-5.12, Table 5.4), and Hertz-Mindlin as LIGGGHTS formulates it for the peer benchmark.
//!
//! ## Structure (YADE's words)
//! - State: [`Spheres`] (structure-of-arrays), [`Clumps`], [`Wall`]s, the neighbour list (`neighbour.rs`) with
//!   per-contact history; parameters in the [`Scene`].
//! - Stages of [`Scene::step`]: `NewtonIntegrator` (first half) -> `Collider` -> `InteractionLoop` ->
//!   `ForceGather` + `WallLoop` + gravity -> `NewtonIntegrator` (second half) -> clump stage. A scene without
//!   walls runs no wall loop, a sphere-only scene no clump stage.
//! - Laws: [`law::Composite`]`<Normal, Damping, Tangential, Rolling>` with zero-sized absent parts; the shipped
//!   combinations are [`law::LinearCoulomb`], [`law::FrictionlessLinear`], [`law::HertzMindlin`],
//!   [`law::FrictionlessHertz`], [`law::HertzMindlinRolling`] and [`law::BurgersLaw`].
//!
//! ## Equations and sources
//! - Hertz-Mindlin (LIGGGHTS `model hertz tangential history`, `normal_model_hertz.h`,
//!   `tangential_model_history.h`): k_n = 4/3 Y* sqrt(R* d), gamma_n = -2 sqrt(5/6) beta sqrt(S_n m*),
//!   S_n = 2 Y* sqrt(R* d), k_t = 8 G* sqrt(R* d), beta = ln e / sqrt(ln^2 e + pi^2); tangential spring history
//!   projected into the tangent plane and capped at mu |F_n|.
//! - Rolling friction (LIGGGHTS `rolling_friction cdt`, `rolling_model_cdt.h`): M_r = -mu_r R* k_n d
//!   (w_rel - (w_rel . n) n) / |w_rel| on i, the elastic normal force only.
//! - Pair values: restitution, friction and rolling friction of a pair of materials are the means of the two
//!   materials' values unless a [`PairOverride`] sets them (LIGGGHTS's `peratomtypepair` matrices; scene files
//!   `[[pairs]]`; [`law::Composite::with_pairs`]).
//! - Linear spring k_n = 2 E R* (YADE FrictPhys), restitution dashpot gamma = -2 beta sqrt(k m*), Cundall-Strack
//!   tangential spring k_t = ratio k_n.
//! - Burgers (Eqs 5.11 and 5.12 with the ERRATA subscripts corrected): exact exponential integration, stable for
//!   any dt; see [`law::burgers`].
//! - Critical time steps: Rayleigh pi r sqrt(rho/G)/(0.1631 nu + 0.8766) for Hertz, sqrt(m/k) for linear
//!   springs, sqrt(m/K_mn) for Burgers; the builder refuses dt above the safety fraction unless overridden.
//!
//! ## Accuracy (tests in `tests/`)
//! Step for step equal to LIGGGHTS-PUBLIC 3.8 within 5e-15 of each quantity's scale on four small scenes with
//! unequal spheres, two materials, per-pair values, initial spins, a plane and rolling friction, and within 1e-15
//! and 6e-12 on a cylinder whose surface moves and a turning mesh plane (`tests/engine/liggghts_trajectories.rs`,
//! LIGGGHTS's own output in `fixtures/peers/liggghts/`); the frictionless linear and Hertz laws equal to YADE's
//! FrictPhys and MindlinPhys within 5e-16 of 1 mm, at YADE's walls too with [`WallRadius::EqualSphere`] (YADE's
//! walls, R* = r / 2, are half as stiff as the default LIGGGHTS ones: `tests/engine/yade_trajectories.rs`).
//! Restitution within 1 % of e for linear and Hertz; Hertz contact time within 1 % of 2.87 (m*^2/(R* E*^2 v))^(1/5);
//! energy drift < 1e-6 over 1e5 steps of an elastic frictionless box; Burgers relaxation equal to the
//! analytic solution to 1e-12 relative at any dt; clump mass properties within 3e-4 (volume) of closed form.
//!
//! ## What it refuses
//! Non-finite or non-positive radii, densities, moduli, dt; Poisson ratios outside (-1, 0.5]; restitution
//! outside (0, 1]; unknown materials; a dt above the safety fraction, a safety fraction outside (0, 1], an
//! overlap limit outside (0, 2] and (scene files) a linear k_t/k_n outside (0, 1], beyond which the critical step
//! would not cover the sticking contact's tangential-rotational mode (omega^2 = 3.5 k_t / m); initial overlaps above
//! the overlap limit; cloud lines without exactly four numbers;
//! cylinder radii not larger than the largest sphere; coincident sphere centres; more than 256 threads; Burgers
//! viscosities outside [1e-3, 1e18] Pa s or moduli above 1e13 Pa; empty or inverted analysis boxes; malformed scene
//! and cloud files. During a run it stops
//! (never panics) on non-finite state, excessive overlap or energy blow-up, naming the particle, the step and a
//! dt to try (at most the admissible step), in the [`StepReport`]; an overlap at a stable step is reported as an
//! overload, which a smaller dt would not cure.
//!
//! ## The pair kernel
//! Per block of owners: a branch-free pass lists the touching slots (four slots per step of the loop where the build
//! targets AVX2 or AVX-512, from a 32-byte `[x, y, z, r]` record per sphere; `touch_scan`), then the contacts are
//! evaluated two or four at a time in SIMD lanes ([`mod@law::lanes`]: `wide::f64x4` where the build targets AVX2 or
//! AVX-512, `f64x2` otherwise; in a baseline x86-64 build the AVX2 form of the kernel is chosen at run time and gives
//! the same bits as the SSE2 one), and their forces are summed lane by lane in slot order. The lane laws equal the
//! scalar laws bit for bit (tested), so wall contacts and contact listings, which use the scalar form, agree with the
//! kernel exactly. On one thread and on a crew of two the kernel also sums each partner's side, per summation group
//! (each group's blocks ascending); otherwise the gather sums it from the slots in the same order, so 1 and N threads
//! give the same bits. On two threads each group prefetches, at the start of each stage, the cache lines it shares with
//! the other thread (the measured cost of two threads at 1,000 spheres is mostly those lines, and where the host places
//! the two vCPUs: docs/PERFORMANCE.md, "dem-core against LIGGGHTS, LAMMPS and YADE"). On a crew of two the kernel and
//! the gather are one two-part stage: each thread gathers the blocks that depend on its own kernel alone right after it
//! and waits for the other thread only before its blocks at the cut, so a step has two hand-offs between the threads
//! instead of three. A thread that has finished its own blocks of a stage (of the two-part stage: its gather blocks,
//! once both kernels are done) takes the blocks the other has not reached, from the end of the other's order, so a vCPU
//! that the host slows down hands work over instead of holding the other up; which thread runs a block changes no
//! result. [`Scene::crew_times`] tells how long each thread waited for the others (the load balance of a run).
//!
//! ## Hand-written parts and why
//! The neighbour grid and the kernels are written here because no crate provides a deterministic half-list
//! DEM kernel over structure-of-arrays; the workspace's `numerics` provides the `[f64; 3]` vector and
//! quaternion helpers ([`math`] re-exports them), rayon the threads, `wide` the SIMD lanes (portable, exact
//! IEEE lane arithmetic), nalgebra the symmetric eigen-decomposition of clump inertia,
//! serde/toml the scene files. The touch pass uses `std::arch` AVX-512 or AVX2 intrinsics directly (compress
//! stores and mask registers, or a permutation table in their place, which `wide` does not offer), with a
//! scalar form that gives the same lists.
//!
//! # Example
//! ```
//! use dem_core::{law::HertzMindlin, Material, SceneBuilder, SphereSpec, Wall};
//!
//! let mut b = SceneBuilder::new();
//! let glass = b.material(Material::settle_benchmark());
//! b.dt_s(1e-5).gravity_m_s2([0.0, 0.0, -9.81]).cundall_damping(0.0);
//! for k in 0..4 {
//!     let z = 1.5e-3 + 2.5e-3 * k as f64;
//!     b.sphere(SphereSpec { pos_m: [0.0, 0.0, z], vel_m_s: [0.0; 3], radius_m: 1e-3, material: glass });
//! }
//! let floor = b.wall(Wall::plane([0.0, 0.0, 0.0], [0.0, 0.0, 1.0]));
//! let law = HertzMindlin::from_materials(&[Material::settle_benchmark()]);
//! let mut scene = b.build(law).expect("valid scene");
//! let report = scene.run(30_000); // 0.3 s: the column falls, bounces (e = 0.5) and comes to rest
//! assert!(report.stop.is_none());
//! // The floor carries the weight of the resting column (4 spheres, 2600 kg/m3, r = 1 mm).
//! let weight = 4.0 * 2600.0 * 4.0 / 3.0 * std::f64::consts::PI * 1e-9 * 9.81;
//! let load = scene.wall_load(floor).unwrap();
//! assert_eq!(load.contacts, 1);
//! assert!((-load.force_n[2] - weight).abs() < 1e-3 * weight, "{load:?} vs {weight}");
//! ```
#![warn(missing_docs)]

pub mod analysis;
pub mod checkpoint;
pub mod clump;
pub mod contacts;
mod crew;
pub mod error;
pub mod io;
pub mod law;
pub mod material;
pub mod math;
mod neighbour;
pub mod particles;
pub mod scene;
pub mod scene_file;
mod touch_scan;
pub mod walls;

pub use clump::{ClumpQuadrature, ClumpRAve, Clumps, MassProperties};
pub use contacts::{ContactForce, WallContactForce};
pub use crew::CrewTimes;
pub use error::DemError;
pub use law::ContactLaw;
pub use material::{Material, PairOverride, PairProperty};
pub use particles::Spheres;
pub use scene::{ClumpSpec, Crew, EnergyReport, Scene, SceneBuilder, SphereSpec, StepReport, StopReason, StopReport};
pub use scene_file::{AnyScene, SceneFile};
pub use walls::{Wall, WallLoad, WallMotion, WallRadius, WallShape};

/// The README's example, compiled and run as a doctest.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
