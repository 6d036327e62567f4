//! dem-core's integration tests through its public API, one module per subject, in one binary.

mod burgers;
mod contact_forces;
mod contact_physics;
mod lanes;
mod liggghts_trajectories;
mod scene_files;
mod stops;
mod yade_trajectories;
