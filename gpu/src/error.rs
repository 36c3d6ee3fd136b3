//! Why GPU work failed: the one error type of the crate.

use std::fmt;

/// What to install for a software adapter, for the messages that find none.
pub const INSTALL_HINT: &str = "for a software adapter install Mesa's Vulkan driver \
    (Debian: apt-get install mesa-vulkan-drivers) or its GL drivers (Debian: apt-get install \
    libegl-mesa0 libgl1-mesa-dri), or pick a backend with WGPU_BACKEND=vulkan|gl";

/// Why GPU work failed.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum GpuError {
    /// No adapter at all on the enabled backends.
    NoAdapter {
        /// The backends that were searched.
        backends: String,
    },
    /// `WGPU_ADAPTER_NAME` matched none of the adapters found.
    NoMatchingAdapter {
        /// The requested name.
        wanted: String,
        /// The adapters that exist.
        found: Vec<String>,
    },
    /// The adapter refused to create a device.
    RequestDevice(String),
    /// A validation error was raised.
    Validation(String),
    /// The GPU ran out of memory.
    OutOfMemory(String),
    /// An internal wgpu error.
    Internal(String),
    /// The device was lost.
    DeviceLost(String),
    /// Mapping a buffer for readback failed.
    Map(String),
    /// Invalid arguments to a helper of this crate.
    InvalidArgument(String),
    /// A technique's setting outside what it can take (see [`SettingError`]).
    Setting(SettingError),
    /// The adapter lacks a capability that a technique needs (see [`crate::Capabilities`]).
    Unsupported {
        /// What cannot run.
        technique: String,
        /// The capability it needs, as the adapter reports it.
        needs: String,
    },
}

impl fmt::Display for GpuError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::NoAdapter { backends } => write!(
                f,
                "no GPU adapter found on backends {backends}; {INSTALL_HINT}"
            ),
            Self::NoMatchingAdapter { wanted, found } => write!(
                f,
                "WGPU_ADAPTER_NAME={wanted:?} matches none of the adapters: {}",
                found.join(", ")
            ),
            Self::RequestDevice(e) => write!(f, "device request failed: {e}"),
            Self::Validation(e) => write!(f, "wgpu validation error: {e}"),
            Self::OutOfMemory(e) => write!(f, "GPU out of memory: {e}"),
            Self::Internal(e) => write!(f, "internal wgpu error: {e}"),
            Self::DeviceLost(e) => write!(f, "GPU device lost: {e}"),
            Self::Map(e) => write!(f, "buffer mapping failed: {e}"),
            Self::InvalidArgument(e) => write!(f, "invalid argument: {e}"),
            Self::Setting(e) => write!(f, "invalid setting: {e}"),
            Self::Unsupported { technique, needs } => write!(
                f,
                "{technique} is not supported on this adapter: it needs {needs}"
            ),
        }
    }
}

impl std::error::Error for GpuError {}

impl From<wgpu::Error> for GpuError {
    fn from(e: wgpu::Error) -> Self {
        match e {
            wgpu::Error::OutOfMemory { .. } => Self::OutOfMemory(e.to_string()),
            wgpu::Error::Validation { .. } => Self::Validation(e.to_string()),
            wgpu::Error::Internal { .. } => Self::Internal(e.to_string()),
        }
    }
}

/// A setting outside its range: which setting, the value it was given, and what it may be.
/// Every technique's settings are checked with the same few checks
/// ([`SettingError::within`], [`SettingError::positive`], ...), so that the message has one
/// shape: `disk taps 0 is not between 1 and 64`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct SettingError {
    /// The setting, as a user knows it ("disk taps", "SSAO samples").
    pub setting: String,
    /// The value it was given, as written.
    pub value: String,
    /// What it may be ("between 1 and 64", "a finite positive number").
    pub allowed: String,
}

impl fmt::Display for SettingError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} {} is not {}", self.setting, self.value, self.allowed)
    }
}

impl std::error::Error for SettingError {}

impl From<SettingError> for GpuError {
    fn from(e: SettingError) -> Self {
        Self::Setting(e)
    }
}

impl SettingError {
    /// `setting` = `value` against what it may be.
    pub fn new(setting: &str, value: impl fmt::Display, allowed: impl Into<String>) -> Self {
        Self {
            setting: setting.to_string(),
            value: value.to_string(),
            allowed: allowed.into(),
        }
    }

    /// `Ok` when `value` lies in `lo..=hi`.
    ///
    /// # Errors
    /// The setting, its value and the range.
    pub fn within<T: PartialOrd + fmt::Display>(
        setting: &str,
        value: T,
        lo: T,
        hi: T,
    ) -> Result<(), Self> {
        if lo <= value && value <= hi {
            Ok(())
        } else {
            Err(Self::new(setting, value, format!("between {lo} and {hi}")))
        }
    }

    /// `Ok` when `value` is at most `hi`.
    ///
    /// # Errors
    /// The setting, its value and the bound.
    pub fn at_most<T: PartialOrd + fmt::Display>(
        setting: &str,
        value: T,
        hi: T,
    ) -> Result<(), Self> {
        if value <= hi {
            Ok(())
        } else {
            Err(Self::new(setting, value, format!("at most {hi}")))
        }
    }

    /// `Ok` for a finite number above 0.
    ///
    /// # Errors
    /// The setting and its value.
    pub fn positive(setting: &str, value: f32) -> Result<(), Self> {
        if value.is_finite() && value > 0.0 {
            Ok(())
        } else {
            Err(Self::new(setting, value, "a finite positive number"))
        }
    }

    /// `Ok` for a finite number not below 0.
    ///
    /// # Errors
    /// The setting and its value.
    pub fn non_negative(setting: &str, value: f32) -> Result<(), Self> {
        if value.is_finite() && value >= 0.0 {
            Ok(())
        } else {
            Err(Self::new(setting, value, "a finite number of at least 0"))
        }
    }

    /// `Ok` for a fraction in `0..1` (1 excluded).
    ///
    /// # Errors
    /// The setting and its value.
    pub fn fraction(setting: &str, value: f32) -> Result<(), Self> {
        if (0.0..1.0).contains(&value) {
            Ok(())
        } else {
            Err(Self::new(setting, value, "in 0..1 (1 excluded)"))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_check_names_the_setting_its_value_and_what_it_may_be() {
        let e = SettingError::within("disk taps", 0, 1, 64).unwrap_err();
        assert_eq!(e.to_string(), "disk taps 0 is not between 1 and 64");
        assert!(SettingError::within("disk taps", 64, 1, 64).is_ok());
        assert_eq!(
            SettingError::at_most("blur radius", 9, 8)
                .unwrap_err()
                .to_string(),
            "blur radius 9 is not at most 8"
        );
        for bad in [0.0, -1.0, f32::NAN, f32::INFINITY] {
            assert!(SettingError::positive("radius", bad).is_err(), "{bad}");
        }
        assert!(SettingError::positive("radius", 1e-6).is_ok());
        assert!(SettingError::non_negative("bias", 0.0).is_ok());
        assert!(SettingError::non_negative("bias", -0.0001).is_err());
        assert!(SettingError::fraction("bleed", 0.0).is_ok());
        assert!(SettingError::fraction("bleed", 1.0).is_err());
        assert_eq!(
            GpuError::from(SettingError::new("x", 2, "even")).to_string(),
            "invalid setting: x 2 is not even"
        );
    }
}
