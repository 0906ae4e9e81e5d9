//! The samples. Every one is plain data: `#[repr(C)]`, `Copy`, no pointers,
//! fixed capacity, a [`Header`] first, and an explicit versioned iceoryx2
//! type name, so two binaries built from different commits refuse to connect
//! instead of misreading each other's bytes. A layout change is a version
//! bump: the size and alignment of each sample are asserted in the tests at
//! the bottom of this file.
//!
//! Enumerations travel as `u8` and are decoded with `TryFrom`, because a
//! discriminant written by another process is not trusted to be valid.

mod clock_tick;
mod drive_command;
mod fused_pose;
mod goal;
mod header;
mod heartbeat;
mod launcher_state;
mod motor_command;
mod motor_feedback;
mod nav_pose;
mod route;
mod sample;
mod scan;
mod stop_request;
mod tracks;
mod wheel_state;

pub use clock_tick::ClockTick;
pub use drive_command::{CommandOrigin, DriveCommand, DriveMode, MissionState, inputs};
pub use fused_pose::{FusedPose, PoseStatus};
pub use goal::Goal;
pub use header::Header;
pub use heartbeat::{HEARTBEAT_NAME_CAPACITY, Heartbeat, ServiceState};
pub use launcher_state::{
    LauncherState, SUPERVISED_CAPACITY, SUPERVISED_NAME_CAPACITY, Supervised, SupervisedPhase,
};
pub use motor_command::MotorCommand;
pub use motor_feedback::MotorFeedback;
pub use nav_pose::{NavPose, NavStatus};
pub use route::{ROUTE_CAPACITY, Route, RouteNode, RouteProgress, RouteStatus};
pub use sample::{InvalidEnum, Sample};
pub use scan::{BeamStatus, SCAN_CAPACITY, ScanFrame};
pub use stop_request::{StopAction, StopRequest, StopSource};
pub use tracks::{TRACK_CAPACITY, Track, TrackClass, TrackList, TrackState};
pub use wheel_state::{
    JITTER_BUCKET_BOUNDS_NS, JITTER_BUCKETS, LATCH_OPERATOR, LATCH_SHUTDOWN, StopReason, WheelState,
};

#[cfg(test)]
mod tests {
    use super::*;
    use core::mem::{align_of, offset_of, size_of};

    fn assert_layout<T: Sample>(size: usize, align: usize) {
        assert_eq!(size_of::<T>(), size, "size of {}", T::TYPE_NAME);
        assert_eq!(align_of::<T>(), align, "alignment of {}", T::TYPE_NAME);
    }

    #[test]
    fn sample_layouts_are_pinned() {
        assert_layout::<ScanFrame>(7632, 8);
        assert_layout::<NavPose>(64, 8);
        assert_layout::<FusedPose>(144, 8);
        assert_layout::<TrackList>(8232, 8);
        assert_layout::<DriveCommand>(72, 8);
        assert_layout::<MotorCommand>(48, 8);
        assert_layout::<MotorFeedback>(40, 8);
        assert_layout::<WheelState>(192, 8);
        assert_layout::<Goal>(48, 8);
        assert_layout::<Heartbeat>(80, 8);
        assert_layout::<ClockTick>(40, 8);
        assert_layout::<LauncherState>(1816, 8);
        assert_layout::<StopRequest>(32, 8);
        assert_layout::<Route>(2096, 8);
        assert_layout::<RouteProgress>(48, 8);
        assert_eq!(size_of::<Supervised>(), 56);
        assert_eq!(size_of::<Track>(), 128);
        assert_eq!(align_of::<Track>(), 4);
    }

    #[test]
    fn header_comes_first_in_every_sample() {
        assert_eq!(offset_of!(ScanFrame, header), 0);
        assert_eq!(offset_of!(NavPose, header), 0);
        assert_eq!(offset_of!(FusedPose, header), 0);
        assert_eq!(offset_of!(TrackList, header), 0);
        assert_eq!(offset_of!(DriveCommand, header), 0);
        assert_eq!(offset_of!(MotorCommand, header), 0);
        assert_eq!(offset_of!(MotorFeedback, header), 0);
        assert_eq!(offset_of!(WheelState, header), 0);
        assert_eq!(offset_of!(Goal, header), 0);
        assert_eq!(offset_of!(Heartbeat, header), 0);
        assert_eq!(offset_of!(ClockTick, header), 0);
        assert_eq!(offset_of!(LauncherState, header), 0);
        assert_eq!(offset_of!(StopRequest, header), 0);
    }

    #[test]
    fn type_names_are_versioned_and_unique() {
        let names = [
            ScanFrame::TYPE_NAME,
            NavPose::TYPE_NAME,
            FusedPose::TYPE_NAME,
            TrackList::TYPE_NAME,
            DriveCommand::TYPE_NAME,
            MotorCommand::TYPE_NAME,
            MotorFeedback::TYPE_NAME,
            WheelState::TYPE_NAME,
            Goal::TYPE_NAME,
            Heartbeat::TYPE_NAME,
            ClockTick::TYPE_NAME,
            LauncherState::TYPE_NAME,
            StopRequest::TYPE_NAME,
            Route::TYPE_NAME,
            RouteProgress::TYPE_NAME,
        ];
        for name in names {
            assert!(name.starts_with("agv::"), "{name}");
            let (_, version) = name.rsplit_once(".v").expect("versioned");
            assert!(version.parse::<u32>().is_ok(), "{name}");
        }
        let mut sorted = names.to_vec();
        sorted.sort();
        sorted.dedup();
        assert_eq!(sorted.len(), names.len());
    }

    #[test]
    fn invalid_enum_byte_is_an_error_not_ub() {
        assert_eq!(DriveMode::try_from(0), Ok(DriveMode::Stop));
        assert_eq!(
            DriveMode::try_from(200),
            Err(InvalidEnum {
                kind: "DriveMode",
                value: 200
            })
        );
        assert_eq!(
            StopReason::try_from(u8::from(StopReason::ProtectiveField)),
            Ok(StopReason::ProtectiveField)
        );
    }
}

#[cfg(test)]
mod type_name_tests {
    use super::*;
    use iceoryx2::prelude::ZeroCopySend;

    fn iceoryx_name<T: Sample>() -> &'static str {
        // SAFETY: type_name only returns the name the derive recorded.
        unsafe { <T as ZeroCopySend>::type_name() }
    }

    #[test]
    fn sample_type_name_is_the_one_iceoryx2_matches_on() {
        assert_eq!(iceoryx_name::<ScanFrame>(), ScanFrame::TYPE_NAME);
        assert_eq!(iceoryx_name::<NavPose>(), NavPose::TYPE_NAME);
        assert_eq!(iceoryx_name::<FusedPose>(), FusedPose::TYPE_NAME);
        assert_eq!(iceoryx_name::<TrackList>(), TrackList::TYPE_NAME);
        assert_eq!(iceoryx_name::<DriveCommand>(), DriveCommand::TYPE_NAME);
        assert_eq!(iceoryx_name::<MotorCommand>(), MotorCommand::TYPE_NAME);
        assert_eq!(iceoryx_name::<MotorFeedback>(), MotorFeedback::TYPE_NAME);
        assert_eq!(iceoryx_name::<WheelState>(), WheelState::TYPE_NAME);
        assert_eq!(iceoryx_name::<Goal>(), Goal::TYPE_NAME);
        assert_eq!(iceoryx_name::<Heartbeat>(), Heartbeat::TYPE_NAME);
        assert_eq!(iceoryx_name::<ClockTick>(), ClockTick::TYPE_NAME);
        assert_eq!(iceoryx_name::<StopRequest>(), StopRequest::TYPE_NAME);
    }

    #[test]
    fn samples_round_trip_through_json() {
        let mut scan = ScanFrame {
            count: 3,
            ..ScanFrame::default()
        };
        scan.ranges_m[1] = 2.5;
        scan.beam_status[1] = BeamStatus::Valid as u8;
        let text = serde_json::to_string(&scan).expect("serialise");
        let back: ScanFrame = serde_json::from_str(&text).expect("deserialise");
        assert_eq!(back, scan);
        assert_eq!(back.valid_range_m(1), Some(2.5));
        assert_eq!(back.valid_range_m(0), None);

        let hb = Heartbeat::new("tracker", 42);
        let text = serde_json::to_string(&hb).expect("serialise");
        assert!(text.contains("\"service\":\"tracker\""), "{text}");
        let back: Heartbeat = serde_json::from_str(&text).expect("deserialise");
        assert_eq!(back.service_name(), "tracker");
    }

    #[test]
    fn corrupt_counts_cannot_index_out_of_bounds() {
        let scan = ScanFrame {
            count: u32::MAX,
            ..ScanFrame::default()
        };
        assert_eq!(scan.len(), SCAN_CAPACITY);
        let tracks = TrackList {
            count: 1000,
            ..TrackList::default()
        };
        assert_eq!(tracks.tracks().len(), TRACK_CAPACITY);
    }
}
