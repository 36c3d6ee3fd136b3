//! The stencil-volume pass over a host's own vertex buffers: the depth pre-pass that a
//! renderer with its own geometry runs instead of gnomon's scene upload.

use super::{STENCIL_FRAME_WGSL, StencilVolumePass};
use crate::error::GpuError;
use crate::host::{HostVertexLayout, ShadowCasters};
use crate::scene::specialised_scene_pipeline;

impl StencilVolumePass {
    /// Adds a depth pre-pass over a host's own vertex buffers, described by `layout` (the
    /// vertex contract of [`crate::host`]), for [`Self::record_host_prepass`]. Its facing
    /// term takes each face's normal from screen derivatives of the world position (the
    /// flat normal gnomon's own upload has), since a host's normals are not read.
    ///
    /// # Errors
    /// [`GpuError::InvalidArgument`] for a layout that breaks the contract.
    pub fn with_host_prepass(
        mut self,
        device: &wgpu::Device,
        layout: HostVertexLayout,
    ) -> Result<Self, GpuError> {
        layout.validate(&device.limits())?;
        let shader = layout.shader(
            device,
            "gnomon stencil_host_prepass.wgsl",
            &format!(
                "{STENCIL_FRAME_WGSL}\n{}",
                include_str!("../../../shaders/stencil_host_prepass.wgsl")
            ),
        );
        let (vertex, instance) = layout.attributes();
        let buffers = layout.buffers(&vertex, &instance);
        let pipeline = specialised_scene_pipeline(
            device,
            "gnomon stencil volume host pre-pass",
            &self.pipeline_layout,
            &shader,
            "vs_host",
            Some(("fs_host", self.visibility_format)),
            Some(wgpu::DepthStencilState {
                format: self.depth_stencil_format,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::Less),
                stencil: wgpu::StencilState::default(),
                bias: wgpu::DepthBiasState::default(),
            }),
            None,
            &buffers,
            &[],
        );
        self.host_prepass = Some((layout, pipeline));
        Ok(self)
    }

    /// [`Self::record_prepass`] over a host's geometry: everything its
    /// [`ShadowCasters::draw_scene`] draws, through the pipeline of
    /// [`Self::with_host_prepass`].
    ///
    /// # Errors
    /// [`GpuError::InvalidArgument`] when the pass has no host pre-pass, or one for another
    /// vertex layout.
    pub fn record_host_prepass<C: ShadowCasters + ?Sized>(
        &self,
        encoder: &mut wgpu::CommandEncoder,
        scene: &C,
        visibility: &wgpu::TextureView,
        depth_stencil: &wgpu::TextureView,
    ) -> Result<(), GpuError> {
        let pipeline = match &self.host_prepass {
            Some((layout, pipeline)) if *layout == scene.vertex_layout() => pipeline,
            Some((layout, _)) => {
                return Err(GpuError::InvalidArgument(format!(
                    "the scene's vertex layout {:?} is not the host pre-pass's {layout:?}",
                    scene.vertex_layout()
                )));
            }
            None => {
                return Err(GpuError::InvalidArgument(
                    "this stencil volume pass has no host pre-pass (with_host_prepass)".into(),
                ));
            }
        };
        let mut pass = self.begin_prepass(
            encoder,
            "gnomon stencil volume host pre-pass",
            visibility,
            depth_stencil,
        );
        pass.set_pipeline(pipeline);
        scene.draw_scene(&mut pass);
        Ok(())
    }
}
