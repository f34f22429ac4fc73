//! `rlsp bench`: the gradient's timing table (the default), the samplers,
//! the question chooser, the joint gradient and the cost model.

mod gradient;
mod joint;
mod queries;
mod samplers;
mod scaling;

pub use gradient::{bench, per_call, stream_bandwidth, time};
pub use joint::bench_joint;
pub use queries::bench_queries;
pub use samplers::bench_samplers;
pub use scaling::bench_scaling;
