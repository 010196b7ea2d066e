//! The algorithms: free functions `f(model, data, inputs…)` that write into [`crate::Data`].

pub mod aba;
pub mod all_terms;
pub mod centroidal;
pub mod cholesky;
pub mod coriolis;
pub(crate) mod coupled;
pub mod crba;
mod crba_chain;
pub mod derivatives;
pub mod energy;
pub mod frame_motion;
pub mod gravity;
pub mod hessian;
pub mod kinematics;
pub mod osim;
pub mod passive;
pub mod regressor;
pub mod rnea;
mod topology;
