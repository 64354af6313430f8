//! The criterion benchmarks of `lagrangian` live in this package's bench targets
//! (`cargo bench -p lagrangian-benches`); this library is empty.
