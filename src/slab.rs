//! Splitting a map for a batch scheduler (`huntmap map --tile I/N`, `huntmap
//! merge`): the part files live in the run layer, [`crate::run::part`]; this
//! module keeps their public names where the binary and the tests find them.

pub use crate::run::part::*;
