// The headless scene of the engine tests: a lavapipe context, the scene render pass, an
// offscreen target and a renderer.
#pragma once

#include <doctest/doctest.h>

#include <cstdint>
#include <memory>

#include "engine/context.h"
#include "engine/renderer.h"
#include "engine/target.h"

namespace mw::engine::test {

struct Scene {
  std::unique_ptr<Context> ctx;
  VkRenderPass pass = VK_NULL_HANDLE;
  std::unique_ptr<OffscreenTarget> target;
  std::unique_ptr<Renderer> renderer;
  ~Scene() {
    target.reset();
    renderer.reset();
    if (ctx && pass) vkDestroyRenderPass(ctx->device(), pass, nullptr);
  }
};

// Fills `s` with a w x h target (doctest REQUIREs on failure).
inline void make_scene(Scene& s, std::uint32_t w, std::uint32_t h) {
  auto ctx = Context::create({.prefer_software = true});
  REQUIRE_MESSAGE(ctx.ok(), (ctx.ok() ? "" : ctx.error().to_string()));
  s.ctx = std::move(*ctx);
  auto pass = create_scene_render_pass(*s.ctx);
  REQUIRE(pass.ok());
  s.pass = *pass;
  auto t = OffscreenTarget::create(*s.ctx, s.pass, w, h);
  REQUIRE(t.ok());
  s.target = std::move(*t);
  auto r = Renderer::create(*s.ctx, s.pass);
  REQUIRE_MESSAGE(r.ok(), (r.ok() ? "" : r.error().to_string()));
  s.renderer = std::move(*r);
}

}  // namespace mw::engine::test
