#![no_main]
//! `read_bytes` as Stl: Ok or Err, never a panic; on Ok a welded mesh.

use ballcover::mesh::MeshFormat;
use libfuzzer_sys::fuzz_target;

#[path = "checks/read.rs"]
mod read_common;

fuzz_target!(|data: &[u8]| {
    read_common::check(data, MeshFormat::Stl);
});
