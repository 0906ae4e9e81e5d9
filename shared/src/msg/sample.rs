//! What every sample shares: the [`Sample`] trait the transport needs, the
//! error for an invalid enum byte, and the macros that declare wire enums and
//! implement [`Sample`].
use super::header::Header;
use core::fmt::Debug;
use iceoryx2::prelude::ZeroCopySend;

/// What the transport needs to know about a sample type.
pub trait Sample: Debug + Copy + Send + ZeroCopySend + 'static {
    /// The iceoryx2 type name, `agv::<Type>.v<N>`.
    const TYPE_NAME: &'static str;
    /// Sequence number and stamp.
    fn header(&self) -> &Header;
    /// Sequence number and stamp, for the publisher to fill in.
    fn header_mut(&mut self) -> &mut Header;
}

/// A byte read from shared memory that is not a valid value of an enum.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("{kind}: invalid value {value}")]
pub struct InvalidEnum {
    /// The enum being decoded.
    pub kind: &'static str,
    /// The offending byte.
    pub value: u8,
}

/// Declares a `u8`-valued enum with `TryFrom<u8>`, `From<Enum> for u8` and a
/// stable lowercase name for logs and JSON.
macro_rules! wire_enum {
    ($(#[$meta:meta])* $name:ident { $($(#[$vmeta:meta])* $variant:ident = $value:literal => $text:literal),+ $(,)? }) => {
        $(#[$meta])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
        #[repr(u8)]
        pub enum $name { $($(#[$vmeta])* $variant = $value),+ }

        impl $name {
            /// Stable lowercase name.
            pub fn as_str(self) -> &'static str {
                match self { $(Self::$variant => $text),+ }
            }
        }
        impl TryFrom<u8> for $name {
            type Error = $crate::msg::sample::InvalidEnum;
            fn try_from(value: u8) -> Result<Self, Self::Error> {
                match value {
                    $($value => Ok(Self::$variant),)+
                    _ => Err($crate::msg::sample::InvalidEnum { kind: stringify!($name), value }),
                }
            }
        }
        impl From<$name> for u8 {
            fn from(value: $name) -> u8 { value as u8 }
        }
        impl core::fmt::Display for $name {
            fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
                f.write_str(self.as_str())
            }
        }
    };
}
pub(crate) use wire_enum;

/// Implements [`Sample`] for a type whose first field is `header`.
macro_rules! sample {
    ($name:ident, $type_name:literal, size = $size:literal, align = $align:literal) => {
        impl $crate::msg::sample::Sample for $name {
            const TYPE_NAME: &'static str = $type_name;
            fn header(&self) -> &$crate::msg::header::Header {
                &self.header
            }
            fn header_mut(&mut self) -> &mut $crate::msg::header::Header {
                &mut self.header
            }
        }
        // A layout change must be deliberate: change the version in the
        // type name together with these numbers.
        const _: () = assert!(core::mem::size_of::<$name>() == $size);
        const _: () = assert!(core::mem::align_of::<$name>() == $align);
    };
}
pub(crate) use sample;
