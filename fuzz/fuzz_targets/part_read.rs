//! Parts arrive from other machines: reading any bytes as a part must return an error
//! or a valid part, never panic or allocate without bound.
#![no_main]
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(part) = pathregen::part::read_part_bytes(data) {
        let n = (part.width * part.height) as usize;
        assert_eq!(part.mean.len(), n);
        assert_eq!(part.count.len(), n);
        assert!(part.samples.0 < part.samples.1);
    }
});
