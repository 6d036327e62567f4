//! The statistics the dissertation uses: OLS with ANOVA ([`ols()`]), min-max normalisation and Box-Cox
//! ([`transform`]), and a small seeded self-organising map ([`som`]).

pub mod ols;
pub mod som;
pub mod transform;

pub use ols::{ols, Anova, Coefficient, OlsFit};
pub use som::{Som, SomParams};
pub use transform::{box_cox, box_cox_inverse, box_cox_search, min_max_normalise, BoxCoxSearch, MinMax};
