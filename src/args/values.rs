//! The structured values of the command's options: each closed word set a clap
//! `ValueEnum`, each value with numbers a `FromStr` type, so that clap checks them where it
//! reads them and names the option in its message.

use gnomon_geometry::silhouette::VolumeLight;
use gnomon_gpu::{DepthCull, DiskKernel, Filter, KernelRadius, LookupBias};
use gnomon_shadowmath::{Fit, SplitScheme, Warp};
use std::fmt;
use std::str::FromStr;

/// Why a value is not one its option takes: what is wrong, and the forms it may have.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct BadValue {
    /// What is wrong with it, where more can be said than "not one of the forms".
    pub problem: Option<String>,
    /// The forms the option takes.
    pub expected: &'static str,
}

impl BadValue {
    fn new(expected: &'static str) -> Self {
        Self {
            problem: None,
            expected,
        }
    }

    fn because(expected: &'static str, problem: impl Into<String>) -> Self {
        Self {
            problem: Some(problem.into()),
            expected,
        }
    }
}

impl fmt::Display for BadValue {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.problem {
            Some(p) => write!(f, "{p} (it takes {})", self.expected),
            None => write!(f, "it takes {}", self.expected),
        }
    }
}

impl std::error::Error for BadValue {}

/// `count` numbers after `NAME=`, each finite and non-negative: `None` when `text` does not
/// start with `NAME=`.
fn numbers(text: &str, name: &str, count: usize) -> Option<Result<Vec<f32>, String>> {
    let rest = text.strip_prefix(name)?.strip_prefix('=')?;
    let parsed: Result<Vec<f32>, _> = rest.split(',').map(|x| x.trim().parse::<f32>()).collect();
    Some(match parsed {
        Err(_) => Err(format!("{rest:?} is not {count} number(s)")),
        Ok(v) if v.len() != count => {
            Err(format!("{name} takes {count} number(s), not {}", v.len()))
        }
        Ok(v) => match v.iter().find(|x| !(x.is_finite() && **x >= 0.0)) {
            Some(x) => Err(format!("{x} is not a finite, non-negative number")),
            None => Ok(v),
        },
    })
}

/// `--fit`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum FitArg {
    /// The whole scene's bounds.
    Scene,
    /// The camera's frustum, clipped to the scene.
    Tight,
    /// Tight, but rotation-invariant and snapped to texels (no shimmer).
    Stable,
}

impl From<FitArg> for Fit {
    fn from(f: FitArg) -> Self {
        match f {
            FitArg::Scene => Self::Scene,
            FitArg::Tight => Self::Tight,
            FitArg::Stable => Self::Stable,
        }
    }
}

/// `--warp`, and each of `--cascade-warps`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum WarpArg {
    /// An orthographic map.
    None,
    /// Perspective shadow maps (Stamminger & Drettakis).
    Psm,
    /// Light-space perspective shadow maps (Wimmer et al.), the optimal near plane.
    Lispsm,
    /// Trapezoidal shadow maps (Martin & Tan), focus at the middle of the range.
    Tsm,
}

impl From<WarpArg> for Warp {
    fn from(w: WarpArg) -> Self {
        match w {
            WarpArg::None => Self::None,
            WarpArg::Psm => Self::Psm,
            WarpArg::Lispsm => Self::Lispsm {
                near_override: None,
            },
            WarpArg::Tsm => Self::Tsm { focus: 0.5 },
        }
    }
}

/// `--cascade-warps`: one warp per cascade, near to far, comma-separated; empty for none.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct WarpList(pub Vec<Warp>);

impl FromStr for WarpList {
    type Err = BadValue;
    fn from_str(text: &str) -> Result<Self, BadValue> {
        const EXPECTED: &str = "warps none, psm, lispsm or tsm, comma-separated";
        if text.trim().is_empty() {
            return Ok(Self(Vec::new()));
        }
        text.split(',')
            .map(|w| {
                <WarpArg as clap::ValueEnum>::from_str(w.trim(), false)
                    .map(Warp::from)
                    .map_err(|_| BadValue::because(EXPECTED, format!("{:?} is no warp", w.trim())))
            })
            .collect::<Result<_, _>>()
            .map(Self)
    }
}

/// `--cull`: the depth pass's culling.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum CullArg {
    /// Back faces culled (the light sees front faces).
    Back,
    /// Front faces culled (the second-depth idea: the light sees back faces).
    Front,
    /// Nothing culled.
    None,
}

impl From<CullArg> for DepthCull {
    fn from(c: CullArg) -> Self {
        match c {
            CullArg::Back => Self::Back,
            CullArg::Front => Self::Front,
            CullArg::None => Self::None,
        }
    }
}

/// `--partition`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum PartitionArg {
    /// One map, or `--cascades`.
    None,
    /// Lloyd et al.'s face partition.
    Faces,
    /// Sample distribution shadow maps.
    Sdsm,
}

/// `--debug`: what to draw.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum DebugArg {
    /// The visibility.
    #[value(alias = "none")]
    Visibility,
    /// One colour per cascade.
    Cascade,
    /// Shadow-map texels per screen pixel.
    Texels,
    /// Stencil volumes' fragments per pixel.
    Overdraw,
    /// The G-buffer's depth.
    GbufferDepth,
    /// The G-buffer's normal.
    GbufferNormal,
    /// The G-buffer's albedo.
    GbufferAlbedo,
}

/// `--bias`: the receiver-side bias.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BiasArg(pub LookupBias);

impl FromStr for BiasArg {
    type Err = BadValue;
    fn from_str(text: &str) -> Result<Self, BadValue> {
        const EXPECTED: &str = "none, auto, constant=D, slope=C,S,MAX, relative=E, \
                                normal-offset=T or receiver-plane=C (non-negative numbers)";
        match text {
            "none" => return Ok(Self(LookupBias::None)),
            "auto" | "automatic" => return Ok(Self(LookupBias::Automatic)),
            _ => {}
        }
        type Make = fn(&[f32]) -> LookupBias;
        let forms: [(&str, usize, Make); 5] = [
            ("constant", 1, |v| LookupBias::Constant(v[0])),
            ("slope", 3, |v| LookupBias::SlopeScaled {
                constant: v[0],
                slope: v[1],
                max: v[2],
            }),
            ("relative", 1, |v| LookupBias::Relative(v[0])),
            ("normal-offset", 1, |v| LookupBias::NormalOffset(v[0])),
            ("receiver-plane", 1, |v| LookupBias::ReceiverPlane(v[0])),
        ];
        for (name, count, make) in forms {
            if let Some(v) = numbers(text, name, count) {
                return v
                    .map(|v| Self(make(&v)))
                    .map_err(|p| BadValue::because(EXPECTED, p));
            }
        }
        Err(BadValue::new(EXPECTED))
    }
}

/// `--raster-bias`: the depth pass's raster bias (wgpu's `DepthBiasState`), `CONSTANT,SLOPE`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RasterBias {
    /// Depth units (an integer).
    pub constant: i32,
    /// Times the polygon's depth slope.
    pub slope: f32,
}

impl FromStr for RasterBias {
    type Err = BadValue;
    fn from_str(text: &str) -> Result<Self, BadValue> {
        const EXPECTED: &str = "CONSTANT,SLOPE (a whole number, then a finite number)";
        let bad = || BadValue::new(EXPECTED);
        let (c, s) = text.split_once(',').ok_or_else(bad)?;
        match (c.trim().parse::<i32>(), s.trim().parse::<f32>()) {
            (Ok(constant), Ok(slope)) if slope.is_finite() => Ok(Self { constant, slope }),
            _ => Err(bad()),
        }
    }
}

/// `--splits`: how cascades cut the view range.
#[derive(Debug, Clone, PartialEq)]
pub struct SplitsArg(pub SplitScheme);

impl FromStr for SplitsArg {
    type Err = BadValue;
    fn from_str(text: &str) -> Result<Self, BadValue> {
        const EXPECTED: &str = "uniform, log or practical=λ (λ in 0..1)";
        match text {
            "uniform" => Ok(Self(SplitScheme::Uniform)),
            "log" | "logarithmic" => Ok(Self(SplitScheme::Logarithmic)),
            other => match numbers(other, "practical", 1) {
                Some(Ok(v)) if v[0] <= 1.0 => Ok(Self(SplitScheme::Practical { lambda: v[0] })),
                Some(Ok(v)) => Err(BadValue::because(
                    EXPECTED,
                    format!("λ {} is above 1", v[0]),
                )),
                Some(Err(p)) => Err(BadValue::because(EXPECTED, p)),
                None => Err(BadValue::new(EXPECTED)),
            },
        }
    }
}

/// `--kernel`: the lookup's filter, checked by [`Filter::validate`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KernelArg(pub Filter);

impl FromStr for KernelArg {
    type Err = BadValue;
    fn from_str(text: &str) -> Result<Self, BadValue> {
        const EXPECTED: &str =
            "nearest, hardware, box=N, tent=3|5|7, poisson=TAPS[,RADIUS], vogel=TAPS[,RADIUS]";
        let bad = |why: &str| BadValue::because(EXPECTED, why);
        let filter = match text.trim() {
            "nearest" | "none" => Filter::Nearest,
            "hardware" | "2x2" => Filter::Hardware2x2,
            other => {
                let (name, rest) = other.split_once('=').ok_or_else(|| bad("no '='"))?;
                let mut parts = rest.split(',').map(str::trim);
                let count: u32 = parts
                    .next()
                    .and_then(|n| n.parse().ok())
                    .ok_or_else(|| bad("the count is not a whole number"))?;
                let radius = match parts.next() {
                    None => KernelRadius::Texels(1.5),
                    Some(r) => match r.strip_suffix('m') {
                        Some(w) => KernelRadius::World(w.parse().map_err(|_| bad("bad radius"))?),
                        None => KernelRadius::Texels(r.parse().map_err(|_| bad("bad radius"))?),
                    },
                };
                if parts.next().is_some() {
                    return Err(bad("too many numbers"));
                }
                match name {
                    "box" | "tent" if rest.contains(',') => {
                        return Err(bad("a box or tent has no radius"));
                    }
                    "box" => Filter::Box { size: count },
                    "tent" => Filter::Tent { size: count },
                    "poisson" | "vogel" => Filter::Disk {
                        kernel: if name == "poisson" {
                            DiskKernel::Poisson
                        } else {
                            DiskKernel::Vogel
                        },
                        taps: count,
                        radius,
                    },
                    _ => return Err(bad("unknown kernel")),
                }
            }
        };
        filter.validate().map_err(|e| bad(&e.to_string()))?;
        Ok(Self(filter))
    }
}

/// `gnomon volume --light`: `x,y,z` (a point light) or `x,y,z,w` (w = 0: a direction
/// toward the light).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VolumeLightArg(pub VolumeLight);

impl FromStr for VolumeLightArg {
    type Err = BadValue;
    fn from_str(text: &str) -> Result<Self, BadValue> {
        const EXPECTED: &str = "x,y,z for a point light or x,y,z,0 for a direction toward it";
        let parts: Vec<&str> = text.split(',').map(str::trim).collect();
        if !(parts.len() == 3 || parts.len() == 4) {
            return Err(BadValue::because(
                EXPECTED,
                format!("{} numbers", parts.len()),
            ));
        }
        let mut v = [0.0f32, 0.0, 0.0, 1.0];
        for (i, p) in parts.iter().enumerate() {
            v[i] = p
                .parse()
                .map_err(|_| BadValue::because(EXPECTED, format!("{p:?} is not a number")))?;
        }
        VolumeLight::from_homogeneous(glam::Vec4::from(v))
            .map(Self)
            .map_err(|e| BadValue::because(EXPECTED, e.to_string()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_forms_parse_and_the_bad_ones_say_why() {
        assert_eq!(
            "slope=1,2,3".parse::<BiasArg>().unwrap().0,
            LookupBias::SlopeScaled {
                constant: 1.0,
                slope: 2.0,
                max: 3.0
            }
        );
        let e = "constant=-1".parse::<BiasArg>().unwrap_err();
        assert!(
            e.to_string().contains("-1 is not a finite, non-negative"),
            "{e}"
        );
        let e = "slope=1,2".parse::<BiasArg>().unwrap_err();
        assert!(e.to_string().contains("takes 3"), "{e}");
        assert!("constant".parse::<BiasArg>().is_err());
        assert_eq!(
            " 2, 1.5".parse::<RasterBias>().unwrap(),
            RasterBias {
                constant: 2,
                slope: 1.5
            }
        );
        assert!("2,inf".parse::<RasterBias>().is_err());
        assert!("2".parse::<RasterBias>().is_err());
        let e = "practical=2".parse::<SplitsArg>().unwrap_err();
        assert!(e.to_string().contains("above 1"), "{e}");
        assert_eq!("".parse::<WarpList>().unwrap().0, Vec::<Warp>::new());
        assert_eq!(
            "lispsm, none".parse::<WarpList>().unwrap().0,
            vec![
                Warp::Lispsm {
                    near_override: None
                },
                Warp::None
            ]
        );
        let e = "lispsm,moon".parse::<WarpList>().unwrap_err();
        assert!(e.to_string().contains("\"moon\" is no warp"), "{e}");
        assert!("box=4".parse::<KernelArg>().is_err());
        assert!("tent=5,2".parse::<KernelArg>().is_err());
    }
}
