//! A host renderer's own geometry in gnomon's passes.
//!
//! gnomon's passes draw a [`GpuScene`] by default, which is gnomon's vertex format. A host
//! engine has its own vertex buffers. It describes where the position lies in them with a
//! [`HostVertexLayout`] (the vertex contract), builds the pass for that layout
//! ([`ShadowDepthPass::for_layout`](crate::ShadowDepthPass::for_layout)), and draws its
//! meshes through [`ShadowCasters`]. [`GpuScene`] is one implementation of the trait.
//!
//! The contract: vertex-buffer slot 0 holds the vertices, with the position at
//! `position_offset` as `Float32x3` (or `Float32x4`, whose w is ignored). Positions are in
//! world space, or, with an [`InstanceTransform`], in object space with a per-instance
//! `world_from_object` matrix in slot 1 (four `Float32x4` columns in a row). Nothing else of
//! the vertex is read. The host sets its buffers and issues its draws inside
//! [`ShadowCasters::draw_casters`]; gnomon sets its own pipeline and bind group 0 first.

use crate::error::GpuError;
use crate::scene::GpuScene;

/// A per-instance `world_from_object` matrix in vertex-buffer slot 1: four `Float32x4`
/// columns starting at `offset` bytes, one row of `array_stride` bytes per instance.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct InstanceTransform {
    /// Bytes between instances.
    pub array_stride: u64,
    /// The first column's offset in a row.
    pub offset: u64,
}

/// Where the position lies in a host's vertex buffers (see the [module](self) docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct HostVertexLayout {
    /// Bytes between vertices in slot 0.
    pub array_stride: u64,
    /// The position's offset in a vertex.
    pub position_offset: u64,
    /// `Float32x3`, or `Float32x4` (w ignored).
    pub position_format: wgpu::VertexFormat,
    /// The per-instance model matrix in slot 1; `None` when positions are in world space.
    pub instance_transform: Option<InstanceTransform>,
}

impl HostVertexLayout {
    /// World-space `Float32x3` positions at `position_offset` in vertices of
    /// `array_stride` bytes, no instance buffer.
    #[must_use]
    pub const fn world_positions(array_stride: u64, position_offset: u64) -> Self {
        Self {
            array_stride,
            position_offset,
            position_format: wgpu::VertexFormat::Float32x3,
            instance_transform: None,
        }
    }

    /// Checks the layout against the vertex contract and the device's limits.
    ///
    /// # Errors
    /// [`GpuError::InvalidArgument`] naming the field: a position format other than
    /// `Float32x3`/`Float32x4`, an offset or stride that is not a multiple of 4, a position
    /// or matrix that does not fit in its stride, or a stride over the device's limit.
    pub fn validate(&self, limits: &wgpu::Limits) -> Result<(), GpuError> {
        let bad = |what: String| {
            Err(GpuError::InvalidArgument(format!(
                "host vertex layout: {what}"
            )))
        };
        let size = match self.position_format {
            wgpu::VertexFormat::Float32x3 => 12,
            wgpu::VertexFormat::Float32x4 => 16,
            other => {
                return bad(format!(
                    "position_format {other:?} is not Float32x3 or Float32x4"
                ));
            }
        };
        let max = u64::from(limits.max_vertex_buffer_array_stride);
        let check = |name: &str, stride: u64, offset: u64, size: u64| {
            if !stride.is_multiple_of(4) || !offset.is_multiple_of(4) {
                return bad(format!(
                    "{name}: stride {stride} and offset {offset} must be multiples of 4"
                ));
            }
            if offset + size > stride {
                return bad(format!(
                    "{name}: {size} bytes at offset {offset} do not fit in a stride of {stride}"
                ));
            }
            if stride > max {
                return bad(format!(
                    "{name}: stride {stride} is over the device's {max}"
                ));
            }
            Ok(())
        };
        check("position", self.array_stride, self.position_offset, size)?;
        if let Some(t) = self.instance_transform {
            check("instance transform", t.array_stride, t.offset, 64)?;
        }
        Ok(())
    }

    /// The WGSL that a pass for this layout starts with: `VertexIn` with the position at
    /// location 0 (and the model's columns at 1–4), and `world_position(v)`.
    pub(crate) fn wgsl(&self) -> String {
        let position = match self.position_format {
            wgpu::VertexFormat::Float32x4 => "vec4<f32>",
            _ => "vec3<f32>",
        };
        let mut out = format!(
            "// The host's vertex (gnomon_gpu::HostVertexLayout): slot 0's position{}.\n\
             struct VertexIn {{\n    @location(0) position: {position},\n",
            if self.instance_transform.is_some() {
                ", slot 1's world_from_object"
            } else {
                ", in world space"
            }
        );
        if self.instance_transform.is_some() {
            for c in 0..4 {
                out += &format!("    @location({}) model{c}: vec4<f32>,\n", c + 1);
            }
        }
        out += "};\n\nfn world_position(v: VertexIn) -> vec3<f32> {\n";
        if self.instance_transform.is_some() {
            out += "    return (mat4x4<f32>(v.model0, v.model1, v.model2, v.model3) \
                    * vec4<f32>(v.position.xyz, 1.0)).xyz;\n";
        } else {
            out += "    return v.position.xyz;\n";
        }
        out += "}\n";
        out
    }

    /// The vertex buffer layouts of a pipeline for this layout, over `attributes`' two
    /// lists: slot 0, and slot 1 with an instance transform.
    pub(crate) fn buffers<'a>(
        &self,
        vertex: &'a [wgpu::VertexAttribute],
        instance: &'a [wgpu::VertexAttribute],
    ) -> Vec<Option<wgpu::VertexBufferLayout<'a>>> {
        let mut out = vec![Some(wgpu::VertexBufferLayout {
            array_stride: self.array_stride,
            step_mode: wgpu::VertexStepMode::Vertex,
            attributes: vertex,
        })];
        if let Some(t) = self.instance_transform {
            out.push(Some(wgpu::VertexBufferLayout {
                array_stride: t.array_stride,
                step_mode: wgpu::VertexStepMode::Instance,
                attributes: instance,
            }));
        }
        out
    }

    /// A shader module of this layout's [`wgsl`](Self::wgsl) followed by `body`.
    pub(crate) fn shader(
        &self,
        device: &wgpu::Device,
        label: &str,
        body: &str,
    ) -> wgpu::ShaderModule {
        device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(label),
            source: wgpu::ShaderSource::Wgsl(format!("{}\n{body}", self.wgsl()).into()),
        })
    }

    /// The attributes of slot 0 and, with an instance transform, slot 1.
    pub(crate) fn attributes(&self) -> (Vec<wgpu::VertexAttribute>, Vec<wgpu::VertexAttribute>) {
        let vertex = vec![wgpu::VertexAttribute {
            format: self.position_format,
            offset: self.position_offset,
            shader_location: 0,
        }];
        let instance = self.instance_transform.map_or_else(Vec::new, |t| {
            (0..4)
                .map(|c| wgpu::VertexAttribute {
                    format: wgpu::VertexFormat::Float32x4,
                    offset: t.offset + 16 * c,
                    shader_location: 1 + c as u32,
                })
                .collect()
        });
        (vertex, instance)
    }
}

/// Geometry that casts shadows into gnomon's passes: a host's meshes, or a [`GpuScene`].
pub trait ShadowCasters {
    /// Where the position lies in the buffers [`Self::draw_casters`] sets.
    fn vertex_layout(&self) -> HostVertexLayout;

    /// Sets the vertex (and index) buffers and records the casters' draws. The pass's
    /// pipeline and bind group 0 are set already.
    fn draw_casters(&self, pass: &mut wgpu::RenderPass<'_>);

    /// Records everything the camera sees, receivers too, in the same layout: the stencil
    /// volumes' depth pre-pass draws this
    /// ([`StencilVolumePass::record_host_prepass`](crate::StencilVolumePass::record_host_prepass)).
    /// By default, the casters alone.
    fn draw_scene(&self, pass: &mut wgpu::RenderPass<'_>) {
        self.draw_casters(pass);
    }
}

/// [`GpuScene`]'s own layout: [`crate::Vertex`] (position at 0 of 24 bytes) and
/// [`crate::InstanceData`] (the model's columns at 0 of 144 bytes).
pub const SCENE_CASTER_LAYOUT: HostVertexLayout = HostVertexLayout {
    array_stride: 24,
    position_offset: 0,
    position_format: wgpu::VertexFormat::Float32x3,
    instance_transform: Some(InstanceTransform {
        array_stride: 144,
        offset: 0,
    }),
};

impl ShadowCasters for GpuScene {
    fn vertex_layout(&self) -> HostVertexLayout {
        SCENE_CASTER_LAYOUT
    }

    fn draw_casters(&self, pass: &mut wgpu::RenderPass<'_>) {
        GpuScene::draw_casters(self, pass);
    }

    fn draw_scene(&self, pass: &mut wgpu::RenderPass<'_>) {
        self.draw_all(pass);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_scene_layout_matches_its_vertex_and_instance_structs() {
        assert_eq!(
            SCENE_CASTER_LAYOUT.array_stride,
            crate::Vertex::LAYOUT.array_stride
        );
        let t = SCENE_CASTER_LAYOUT.instance_transform.unwrap();
        assert_eq!(t.array_stride, crate::InstanceData::LAYOUT.array_stride);
        assert_eq!(
            std::mem::offset_of!(crate::InstanceData, model) as u64,
            t.offset
        );
        assert!(
            SCENE_CASTER_LAYOUT
                .validate(&wgpu::Limits::default())
                .is_ok()
        );
    }

    #[test]
    fn bad_layouts_are_named() {
        let limits = wgpu::Limits::default();
        let err = |l: HostVertexLayout| l.validate(&limits).unwrap_err().to_string();
        let mut l = HostVertexLayout::world_positions(32, 24);
        assert!(err(l).contains("do not fit"), "{}", err(l));
        l.position_offset = 2;
        assert!(err(l).contains("multiples of 4"), "{}", err(l));
        l.position_offset = 0;
        l.position_format = wgpu::VertexFormat::Float16x4;
        assert!(err(l).contains("position_format"), "{}", err(l));
        l.position_format = wgpu::VertexFormat::Float32x4;
        l.instance_transform = Some(InstanceTransform {
            array_stride: 48,
            offset: 0,
        });
        assert!(err(l).contains("instance transform"), "{}", err(l));
        let l = HostVertexLayout::world_positions(
            u64::from(limits.max_vertex_buffer_array_stride) + 4,
            0,
        );
        assert!(err(l).contains("over the device"), "{}", err(l));
    }

    #[test]
    fn the_generated_vertex_input_is_valid_wgsl() {
        for layout in [
            SCENE_CASTER_LAYOUT,
            HostVertexLayout::world_positions(16, 4),
        ] {
            let src = format!(
                "{}\n@vertex fn vs(v: VertexIn) -> @builtin(position) vec4<f32> {{ return vec4<f32>(world_position(v), 1.0); }}",
                layout.wgsl()
            );
            let module = naga::front::wgsl::parse_str(&src).expect("parses");
            naga::valid::Validator::new(
                naga::valid::ValidationFlags::all(),
                naga::valid::Capabilities::empty(),
            )
            .validate(&module)
            .expect("validates");
        }
    }
}
