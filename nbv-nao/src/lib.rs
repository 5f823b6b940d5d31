//! nbv-nao: the NAO model, movement primitives, reachability and executors
//! (filled in by issues 6, 8 and 9).

pub mod qi;
