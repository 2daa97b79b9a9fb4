// PLACEHOLDER until the path tracer lands (issue 5): fills a grey image.
#include "renderer/trace/frame_renderer.h"

namespace facefarm {

struct FrameRenderer::Impl {
  SceneSpec scene;
};

FrameRenderer::FrameRenderer(const SceneSpec& scene) : impl_(std::make_unique<Impl>()) {
  impl_->scene = scene;
}
FrameRenderer::~FrameRenderer() = default;
void FrameRenderer::set_geometry(const anim::FrameGeometry&) {}

Image FrameRenderer::render(int, const RenderProgress&, RenderStats*) {
  Image img(impl_->scene.render.width, impl_->scene.render.height, {"R", "G", "B", "A"});
  for (auto& v : img.data) v = 0.18f;
  return img;
}

}  // namespace facefarm
