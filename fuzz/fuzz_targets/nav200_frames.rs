//! Arbitrary bytes off the NAV-200's serial line: framing, then the reply
//! and request parsers. None may panic; every frame out is valid.
#![no_main]
use agv_nav200::frame::{Framer, bcc};
use agv_nav200::message::{Reply, Request};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let mut framer = Framer::new();
    let (a, b) = data.split_at(data.len() / 3);
    for chunk in [a, b] {
        framer.push(chunk, |frame| {
            let wire = frame.encode().expect("a received frame re-encodes");
            assert_eq!(bcc(&wire), 0);
            let _ = Reply::parse(&frame);
            let _ = Request::parse(&frame);
        });
    }
});
