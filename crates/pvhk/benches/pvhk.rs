//! PVHK benchmarks (being written).
fn main() {}
