//! Arbitrary bytes off the LMS-151's TCP stream: framing, then every parser
//! the driver runs on a frame. None may panic.
#![no_main]
use agv_lms151::command::Telegram;
use agv_lms151::framing::Framer;
use agv_lms151::scandata::ScanData;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let mut framer = Framer::new();
    let (a, b) = data.split_at(data.len() / 2);
    for chunk in [a, b] {
        framer.push(chunk, |payload| {
            let _ = Telegram::split(payload);
            if let Ok(scan) = ScanData::parse(payload) {
                // What parses must format and parse back to the same thing.
                let again = ScanData::parse(scan.format().as_bytes());
                assert_eq!(again.as_ref().ok(), Some(&scan));
            }
        });
    }
    let _ = ScanData::parse(data);
});
