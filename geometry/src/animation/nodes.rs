//! A node hierarchy's motion (glTF's node tree): the chain of nodes from a root down to the
//! node that holds an instance, a light or a camera, some of them animated by translation,
//! rotation and scale tracks, composed parent first at each time.

use super::{AnimationError, Track};
use glam::{Affine3A, Quat, Vec3};

/// One node of a chain: a fixed local transform, or one whose translation, rotation and
/// scale are tracks (each optional: the node's own value where absent).
#[derive(Debug, Clone, PartialEq)]
pub enum NodeLink {
    /// A transform that does not move (a run of fixed nodes is one link).
    Fixed(Affine3A),
    /// An animated node: T·R·S, glTF's order.
    Moving {
        /// The node's own translation, rotation and scale, where a track is absent.
        rest: (Vec3, Quat, Vec3),
        /// The translation over time.
        translation: Option<Track<Vec3>>,
        /// The rotation over time.
        rotation: Option<Track<Quat>>,
        /// The scale per axis over time.
        scale: Option<Track<Vec3>>,
    },
}

impl NodeLink {
    /// The link's local transform at `time`.
    #[must_use]
    pub fn local(&self, time: f32) -> Affine3A {
        match self {
            Self::Fixed(m) => *m,
            Self::Moving {
                rest: (t, r, s),
                translation,
                rotation,
                scale,
            } => Affine3A::from_scale_rotation_translation(
                scale.as_ref().map_or(*s, |k| k.sample(time)),
                rotation.as_ref().map_or(*r, |k| k.sample(time)).normalize(),
                translation.as_ref().map_or(*t, |k| k.sample(time)),
            ),
        }
    }

    fn moves(&self) -> bool {
        matches!(self, Self::Moving { .. })
    }
}

/// The nodes from a root down to one node, parent first: its world transform at a time is
/// the product of their local transforms.
#[derive(Debug, Clone, PartialEq)]
pub struct NodeChain {
    links: Vec<NodeLink>,
}

impl NodeChain {
    /// A chain of `links`, root first; runs of fixed links are multiplied into one.
    ///
    /// # Errors
    /// A fixed link that is not finite, or a chain that moves nothing (`path` names it).
    pub fn new(path: &str, links: Vec<NodeLink>) -> Result<Self, AnimationError> {
        let mut merged: Vec<NodeLink> = Vec::with_capacity(links.len());
        for link in links {
            if let NodeLink::Fixed(m) = &link
                && !(m.matrix3.is_finite() && m.translation.is_finite())
            {
                return Err(AnimationError::Parameter {
                    path: path.into(),
                    problem: "a node's transform is not finite".into(),
                });
            }
            match (merged.last_mut(), &link) {
                (Some(NodeLink::Fixed(parent)), NodeLink::Fixed(child)) => *parent *= *child,
                _ => merged.push(link),
            }
        }
        if !merged.iter().any(NodeLink::moves) {
            return Err(AnimationError::Parameter {
                path: path.into(),
                problem: "no node of the chain is animated".into(),
            });
        }
        Ok(Self { links: merged })
    }

    /// The links, root first.
    #[must_use]
    pub fn links(&self) -> &[NodeLink] {
        &self.links
    }

    /// The world transform of the chain's last node at `time`.
    #[must_use]
    pub fn world(&self, time: f32) -> Affine3A {
        self.links
            .iter()
            .fold(Affine3A::IDENTITY, |world, link| world * link.local(time))
    }
}
