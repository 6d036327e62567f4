//! voronoi-cvt's integration tests, one module per subject, in one binary.

mod cvt_fill;
mod tessellation;
