//! The jobs behind the subcommands: each composes the layers below (records, reduction,
//! forward models, identification, reports) into one library call that the CLI and the
//! integration tests make alike.
mod reduce;

pub use reduce::{reduce_files, ReduceRun};
