//! Penumbra wedges (lecture, "Soft shadow volumes"; Assarsson & Akenine-Möller 2003) as a
//! reusable pass: the wedges' per-pixel terms added into a float target, then one
//! full-screen pass that combines them with a hard shadow volume's visibility of the
//! light's centre. Both read receivers from a [`GBuffer`]. The wedge geometry (each edge's
//! screen hull, [`wedge_triangles`]) comes from the caller, from any silhouette.
//!
//! | target | format | contents |
//! |---|---|---|
//! | terms | [`WEDGE_TERMS_FORMAT`] | r: the summed signed shares of the light the edges add |

use crate::error::GpuError;
use crate::kit::{texture_entry, uniform_entry};
use crate::passes::deferred::GBuffer;
use crate::passes::render_pipeline;
use crate::scene::{clearing_pass, scene_shader};
use bytemuck::{Pod, Zeroable};
use glam::{Mat4, Vec2, Vec3};
use gnomon_shadowmath::Aabb;
use gnomon_shadowmath::wedge::{
    WedgeLight, clip_half_plane, clip_hull_to_box, convex_hull, wedge_bound,
};

/// The wedge terms' target format: blendable on every adapter wgpu runs on.
pub const WEDGE_TERMS_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R16Float;

/// The most polygon corners the pass's uniform holds.
const MAX_CORNERS: usize = 32;

#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
struct WedgeUniform {
    world_from_clip: [[f32; 4]; 4],
    centre: [f32; 4],
    normal: [f32; 4],
    tangent: [f32; 4],
    reach: [f32; 4],
    corners: [[f32; 4]; MAX_CORNERS / 2],
}

const _: () = assert!(std::mem::size_of::<WedgeUniform>() == 384);

/// One wedge vertex: a clip-space position and the edge it belongs to.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable, PartialEq)]
pub struct WedgeVertex {
    /// Clip-space position (depth is not tested).
    pub clip: [f32; 4],
    /// The edge's start, world units (w unused).
    pub from: [f32; 4],
    /// The edge's end.
    pub to: [f32; 4],
}

const WEDGE_LAYOUT: wgpu::VertexBufferLayout<'static> = wgpu::VertexBufferLayout {
    array_stride: 48,
    step_mode: wgpu::VertexStepMode::Vertex,
    attributes: &wgpu::vertex_attr_array![0 => Float32x4, 1 => Float32x4, 2 => Float32x4],
};

/// Appends to `out` the triangles that cover, on screen, the part of the wedge of the
/// silhouette edge `from → to` of `light` inside `bounds` (the scene's box), through
/// `clip_from_world`: the convex hull of the projected [`wedge_bound`] (`corners`:
/// [`WedgeLight::corners`]) inside the box and in front of the eye, clipped to the screen.
/// Where the edge is too close to the light for a bound, the hull is the whole screen.
/// Returns the triangles appended, and whether the hull is the whole screen for that
/// reason.
pub fn wedge_triangles(
    clip_from_world: Mat4,
    light: &WedgeLight,
    corners: &[Vec3],
    bounds: &Aabb,
    (from, to): (Vec3, Vec3),
    out: &mut Vec<WedgeVertex>,
) -> (usize, bool) {
    // The bound's part inside the scene's box (clipping stops adding faces past 160
    // points: the bound stays a bound).
    let bound = wedge_bound(light, from, to, corners, bounds)
        .map(|b| clip_hull_to_box(&b, bounds, 160))
        .unwrap_or_default();
    let mut whole = bound.is_empty();
    // The hull's part in front of the eye: the points in front, and where every segment
    // from one in front to one behind crosses the plane `w = NEAR_W` (a clipped convex
    // hull is the hull of those).
    const NEAR_W: f32 = 1e-3;
    let clip: Vec<glam::Vec4> = bound
        .iter()
        .map(|p| clip_from_world * p.extend(1.0))
        .collect();
    if clip.iter().any(|c| !c.is_finite()) {
        whole = true;
    }
    let mut screen: Vec<Vec2> = Vec::with_capacity(4 * clip.len());
    if !whole {
        for a in clip.iter().filter(|c| c.w >= NEAR_W) {
            screen.push(Vec2::new(a.x, a.y) / a.w);
            for b in clip.iter().filter(|c| c.w < NEAR_W) {
                let t = (a.w - NEAR_W) / (a.w - b.w);
                let c = *a + (*b - *a) * t;
                screen.push(Vec2::new(c.x, c.y) / NEAR_W);
            }
        }
    }
    // A margin of a little over one pixel at 4096² keeps edge pixels in.
    const EDGE: f32 = 1.001;
    let mut hull = if whole {
        vec![
            Vec2::new(-EDGE, -EDGE),
            Vec2::new(EDGE, -EDGE),
            Vec2::new(EDGE, EDGE),
            Vec2::new(-EDGE, EDGE),
        ]
    } else {
        convex_hull(&screen)
    };
    for (along, offset) in [
        (Vec2::X, EDGE),
        (Vec2::NEG_X, EDGE),
        (Vec2::Y, EDGE),
        (Vec2::NEG_Y, EDGE),
    ] {
        if hull.len() < 3 {
            return (0, whole);
        }
        hull = clip_half_plane(&hull, along, offset);
    }
    if hull.len() < 3 {
        return (0, whole);
    }
    let (f, t) = (from.extend(1.0).to_array(), to.extend(1.0).to_array());
    let vertex = |p: Vec2| WedgeVertex {
        clip: [p.x, p.y, 0.5, 1.0],
        from: f,
        to: t,
    };
    for k in 1..hull.len() - 1 {
        out.extend([vertex(hull[0]), vertex(hull[k]), vertex(hull[k + 1])]);
    }
    (hull.len() - 2, whole)
}

/// The penumbra-wedge pass.
#[derive(Debug)]
pub struct PenumbraWedgePass {
    wedge: wgpu::RenderPipeline,
    combine: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    combine_layout: wgpu::BindGroupLayout,
    uniform: wgpu::Buffer,
}

impl PenumbraWedgePass {
    /// The pass, writing visibility in `visibility_format`.
    #[must_use]
    pub fn new(device: &wgpu::Device, visibility_format: wgpu::TextureFormat) -> Self {
        let shader = scene_shader(
            device,
            "gnomon wedges.wgsl",
            include_str!("../../shaders/wedges.wgsl"),
        );
        let unfilterable = wgpu::TextureSampleType::Float { filterable: false };
        let d2 = wgpu::TextureViewDimension::D2;
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("gnomon wedge layout"),
            entries: &[
                uniform_entry(0, wgpu::ShaderStages::FRAGMENT),
                texture_entry(1, unfilterable, d2),
                texture_entry(2, unfilterable, d2),
            ],
        });
        let combine_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("gnomon wedge combine layout"),
            entries: &[
                texture_entry(0, unfilterable, d2),
                texture_entry(1, unfilterable, d2),
            ],
        });
        let uniform = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("gnomon wedge uniform"),
            size: std::mem::size_of::<WedgeUniform>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let pipeline = |label: &str,
                        groups: &[Option<&wgpu::BindGroupLayout>],
                        vertex,
                        fragment: &str,
                        target: wgpu::ColorTargetState| {
            render_pipeline(
                device,
                label,
                &shader,
                groups,
                vertex,
                (fragment, &[]),
                &[Some(target)],
                None,
            )
        };
        let wedge = pipeline(
            "gnomon penumbra wedges",
            &[Some(&layout)],
            ("vs_wedge", &[Some(WEDGE_LAYOUT)]),
            "fs_wedge",
            wgpu::ColorTargetState {
                format: WEDGE_TERMS_FORMAT,
                blend: Some(wgpu::BlendState {
                    color: wgpu::BlendComponent {
                        src_factor: wgpu::BlendFactor::One,
                        dst_factor: wgpu::BlendFactor::One,
                        operation: wgpu::BlendOperation::Add,
                    },
                    alpha: wgpu::BlendComponent::REPLACE,
                }),
                write_mask: wgpu::ColorWrites::RED,
            },
        );
        let combine = pipeline(
            "gnomon wedge combine",
            &[Some(&layout), Some(&combine_layout)],
            ("vs_fullscreen", &[]),
            "fs_combine",
            wgpu::ColorTargetState {
                format: visibility_format,
                blend: None,
                write_mask: wgpu::ColorWrites::ALL,
            },
        );
        Self {
            wedge,
            combine,
            layout,
            combine_layout,
            uniform,
        }
    }

    /// Writes the frame's light and camera (`clip_from_world`: the G-buffer's camera).
    ///
    /// # Errors
    /// [`GpuError::Setting`] for a light polygon of more than 32 corners.
    pub fn write_frame(
        &self,
        queue: &wgpu::Queue,
        light: &WedgeLight,
        clip_from_world: Mat4,
    ) -> Result<(), GpuError> {
        crate::error::SettingError::at_most(
            "penumbra wedges' light polygon corners",
            light.polygon.len(),
            MAX_CORNERS,
        )?;
        let mut corners = [[0.0; 4]; MAX_CORNERS / 2];
        for (i, c) in light.polygon.iter().enumerate() {
            corners[i / 2][2 * (i % 2)] = c.x;
            corners[i / 2][2 * (i % 2) + 1] = c.y;
        }
        let u = WedgeUniform {
            world_from_clip: clip_from_world.inverse().to_cols_array_2d(),
            centre: light
                .centre
                .extend(if light.sphere { 1.0 } else { 0.0 })
                .to_array(),
            normal: light.normal.extend(light.polygon.len() as f32).to_array(),
            tangent: light.tangent.extend(1.0 / light.area).to_array(),
            reach: [
                light
                    .polygon
                    .iter()
                    .map(|c| c.length_squared())
                    .fold(0.0, f32::max)
                    * 1.0001,
                0.0,
                0.0,
                0.0,
            ],
            corners,
        };
        queue.write_buffer(&self.uniform, 0, bytemuck::bytes_of(&u));
        Ok(())
    }

    fn bind_group(&self, device: &wgpu::Device, gbuffer: &GBuffer) -> wgpu::BindGroup {
        device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("gnomon wedge bind group"),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: self.uniform.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::TextureView(&gbuffer.depth_view),
                },
                wgpu::BindGroupEntry {
                    binding: 2,
                    resource: wgpu::BindingResource::TextureView(&gbuffer.normal_view),
                },
            ],
        })
    }

    /// Clears `terms` ([`WEDGE_TERMS_FORMAT`]) to 0 and adds every wedge's terms into it:
    /// `vertices` holds `count` vertices of [`WedgeVertex`] triangles.
    pub fn record_wedges(
        &self,
        device: &wgpu::Device,
        encoder: &mut wgpu::CommandEncoder,
        gbuffer: &GBuffer,
        terms: &wgpu::TextureView,
        vertices: &wgpu::Buffer,
        count: u32,
    ) {
        let group = self.bind_group(device, gbuffer);
        let mut pass = clearing_pass(
            encoder,
            "gnomon penumbra wedges",
            terms,
            wgpu::Color::TRANSPARENT,
            None,
        );
        if count == 0 {
            return;
        }
        pass.set_pipeline(&self.wedge);
        pass.set_bind_group(0, &group, &[]);
        pass.set_vertex_buffer(0, vertices.slice(..));
        pass.draw(0..count, 0..1);
    }

    /// Writes every pixel of `visibility`: `hard` (the centre's hard visibility, 1 = lit)
    /// times the light's share above the horizon, plus `terms`, clamped to `[0, 1]`; 0 for
    /// the background.
    pub fn record_combine(
        &self,
        device: &wgpu::Device,
        encoder: &mut wgpu::CommandEncoder,
        gbuffer: &GBuffer,
        hard: &wgpu::TextureView,
        terms: &wgpu::TextureView,
        visibility: &wgpu::TextureView,
    ) {
        let group = self.bind_group(device, gbuffer);
        let inputs = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("gnomon wedge combine bind group"),
            layout: &self.combine_layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::TextureView(hard),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: wgpu::BindingResource::TextureView(terms),
                },
            ],
        });
        let mut pass = clearing_pass(
            encoder,
            "gnomon wedge combine",
            visibility,
            wgpu::Color::TRANSPARENT,
            None,
        );
        pass.set_pipeline(&self.combine);
        pass.set_bind_group(0, &group, &[]);
        pass.set_bind_group(1, &inputs, &[]);
        pass.draw(0..3, 0..1);
    }
}
